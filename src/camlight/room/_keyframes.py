"""The keyframe graph of the room capture's tracker (camlight.room.registration): keyframes
and the edges between them, ORB matching of keyframes, loop closure, the joining of floating
stretches to the home pose, and rotation averaging over the graph (Gauss-Newton on so(3), the
home keyframe fixed, edges weighted by their inliers, inconsistent loop edges dropped),
and one frame's result (`FrameRegistration`, re-exported by camlight.room.registration).
`RotationTracker` (camlight.room._tracker) takes these methods from `_KeyframeGraph`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np

from ._rotations import angle_between_rad, ransac_rotation, rotation_exp, rotation_log

#: the rest is private: RotationTracker (camlight.room._tracker) is the API
__all__ = ["FrameRegistration"]

#: pyramidal Lucas-Kanade: 15 x 15 windows on 4 levels (motions up to about 60 pixels)
_LK = dict(winSize=(15, 15), maxLevel=3, minEigThreshold=1.5e-4,
           criteria=(cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01))


@dataclass
class _Keyframe:
    frame: int
    grey: np.ndarray
    points: np.ndarray        # (k, 2) float32 corners (x, y) in tracking pixels
    rays: np.ndarray          # (k, 3) their camera rays
    orb_rays: np.ndarray      # (m, 3) ORB keypoints' rays
    descriptors: np.ndarray | None
    rotation: np.ndarray      # world_from_camera, current estimate
    segment: int = 0          # 0: anchored to home; others float until linked to it
    photo: list | None = None  # PhotometricAligner.images of the frame


@dataclass
class _Edge:
    a: int
    b: int
    a_from_b: np.ndarray
    weight: float
    kind: str = "track"


@dataclass(frozen=True)
class FrameRegistration:
    """One frame's result: its rotation (None if skipped), the keyframe it was measured
    against and keyframe_from_frame, and how many tracked rays agreed.

    Attributes
    ----------
    index : the frame's number, from 0 (the home frame).
    rotation : (3, 3) world_from_camera as estimated when the frame was added (before loop
        closures refine it), or None if skipped.
    keyframe : the index of its keyframe, or None.
    keyframe_from_frame : (3, 3) its rotation relative to that keyframe, or None.
    inliers : how many tracked rays agreed.
    status : "home", "tracked", "keyframe", "relocalized", "direct" (photometric, from the
        previous frame), "recovered" (photometric, after skipped frames), "floating" or
        "skipped".
    floating : tracked, in a stretch not (yet) linked to the home pose.
    """

    index: int
    rotation: np.ndarray | None
    keyframe: int | None
    keyframe_from_frame: np.ndarray | None
    inliers: int
    status: str  # "home", "tracked", "keyframe", "relocalized", "direct", "recovered",
    # "floating", "skipped"
    floating: bool = False  # tracked, in a stretch not (yet) linked to the home pose


class _KeyframeGraph:
    """The keyframe-graph half of `RotationTracker` (matching, loop closure, linking,
    rotation averaging); its state (keyframes, edges, options, ...) is the tracker's."""

    def _match(self, kf: _Keyframe, desc: np.ndarray | None, rays: np.ndarray,
               predicted: np.ndarray | None, min_inliers: int | None = None
               ) -> tuple[np.ndarray | None, int]:
        """kf_from_frame from ORB matches (or None), and its inlier count (at least
        `min_inliers`, default options.loop_min_inliers). With `predicted` (kf_from_frame
        expected from the current estimates), a result far from it is refused."""
        least = self.options.loop_min_inliers if min_inliers is None else min_inliers
        good = self._ratio_matches(kf, desc)
        if len(good) < least:
            return None, 0
        a = rays[[m.queryIdx for m in good]]
        b = kf.orb_rays[[m.trainIdx for m in good]]
        r, inl = ransac_rotation(a, b, 2.0 * self.threshold_rad, self.rng, iterations=128)
        n = int(np.count_nonzero(inl))
        if r is None or n < least or n < 0.25 * len(good):
            return None, n
        if predicted is not None and angle_between_rad(r, predicted) > math.radians(15.0):
            return None, n
        return r, n

    def _ratio_matches(self, kf: _Keyframe, desc: np.ndarray | None) -> list:
        """The ORB matches of `desc` into the keyframe's that pass Lowe's ratio test (none
        when either side has fewer than 8 descriptors)."""
        if desc is None or kf.descriptors is None or len(desc) < 8 or len(kf.descriptors) < 8:
            return []
        pairs = self.matcher.knnMatch(desc, kf.descriptors, k=2)
        return [m[0] for m in pairs if len(m) == 2 and m[0].distance < 0.8 * m[1].distance]

    def _guided(self, old: _Keyframe, new: _Keyframe) -> tuple[np.ndarray | None, int]:
        """old_from_new by tracking the old keyframe's corners into the new one, starting where
        the current estimates put them (Lucas-Kanade on the exposure-free tracking frames,
        checked backward, then the RANSAC fit): the loop closure's match."""
        if len(old.points) < self.options.loop_min_inliers:
            return None, 0
        new_from_old = new.rotation.T @ old.rotation
        rows, cols, ok = self.track_camera.direction_to_pixel(old.rays @ new_from_old.T)
        if np.count_nonzero(ok) < self.options.loop_min_inliers:
            return None, 0
        p0 = old.points[ok].reshape(-1, 1, 2)
        guess = np.stack([cols[ok], rows[ok]], axis=-1).astype(np.float32).reshape(-1, 1, 2)
        p1, st, _ = cv2.calcOpticalFlowPyrLK(old.grey, new.grey, p0, guess,
                                             flags=cv2.OPTFLOW_USE_INITIAL_FLOW, **_LK)
        p0b, stb, _ = cv2.calcOpticalFlowPyrLK(new.grey, old.grey, p1, p0.copy(),
                                               flags=cv2.OPTFLOW_USE_INITIAL_FLOW, **_LK)
        good = (st.ravel() == 1) & (stb.ravel() == 1) & \
            (np.linalg.norm((p0b - p0).reshape(-1, 2), axis=1) < 1.0)
        if np.count_nonzero(good) < self.options.loop_min_inliers:
            return None, 0
        a = self._rays(p1.reshape(-1, 2)[good])
        b = old.rays[ok][good]
        r, inl = ransac_rotation(a, b, self.threshold_rad, self.rng)
        n = int(np.count_nonzero(inl))
        if r is None or n < self.options.loop_min_inliers or n < 0.5 * np.count_nonzero(good):
            return None, n
        return r, n

    def _close_loops(self, kf: _Keyframe) -> None:
        """Match a new keyframe against older ones whose optical axes lie near its own (the
        nearest few among those at least `loop_gap` keyframes back, and the home keyframe),
        and re-optimize the graph when one matched."""
        me = len(self.keyframes) - 1
        if me < 2:
            return
        self._link_segments(kf)
        added = False
        photo_ok = kf.photo is not None and \
            kf.frame - self._last_photo_loop >= self.options.photo_loop_every
        # the oldest first: its photometric match undoes most drift
        for j in sorted(self._loop_candidates(kf, me)):
            old = self.keyframes[j]
            # a camera registered photometrically first (options.photo_primary_width) has
            # too few pixels for corners: their matches, a pixel of 0.9 degrees wide, outweighed
            # the photometric edges and bent a 70 x 40 camera's sweep by degrees
            r, n = (None, 0) if self.camera.width < self.options.photo_primary_width else \
                self._guided(old, kf)
            if r is None and photo_ok and old.photo is not None:
                # few corners: the photometric fit from where the estimates put it (drift of
                # a degree or two is within its coarsest level's reach)
                self._last_photo_loop = kf.frame
                photo_ok = False
                fit = self.photo.align(old.photo, kf.photo, old.rotation.T @ kf.rotation)
                if fit.rotation is not None:
                    r, n = fit.rotation, 20
            if r is not None:
                self.edges.append(_Edge(j, me, r, float(n), "loop"))
                self.loop_closures += 1
                added = True
        if added:
            self._optimize()

    def _loop_candidates(self, kf: _Keyframe, me: int) -> list[int]:
        """The keyframes a new one (number `me`) is tried against for a loop: of its stretch,
        at least `loop_gap` back, with axes within `loop_axis_deg`, the nearest
        `loop_tries` (and home when it is near)."""
        o = self.options
        axis = kf.rotation[:, 2]
        near = []
        for j, other in enumerate(self.keyframes[:max(me - o.loop_gap, 0)]):
            if other.segment != kf.segment:
                continue
            ang = math.acos(float(np.clip(other.rotation[:, 2] @ axis, -1, 1)))
            if ang < math.radians(o.loop_axis_deg):
                near.append((ang, j))
        near.sort()
        tried = [j for _, j in near[:o.loop_tries]]
        if 0 not in tried and any(j == 0 for _, j in near):
            tried.append(0)
        return tried

    def _anchors(self) -> list[int]:
        """The first keyframe of every stretch: fixed in the optimization (home: the world)."""
        first: dict[int, int] = {}
        for j, k in enumerate(self.keyframes):
            first.setdefault(k.segment, j)
        return list(first.values())

    def _link_segments(self, kf: _Keyframe) -> None:
        """Join a floating stretch to another (the home one first) when the new keyframe's ORB
        features match a keyframe of the other: the floating stretch is turned as a whole so
        that the match holds, then both are one, and the graph optimization refines them."""
        me = len(self.keyframes) - 1
        others = [(float(k.rotation[:, 2] @ kf.rotation[:, 2]), j)
                  for j, k in enumerate(self.keyframes[:-1]) if k.segment != kf.segment]
        if not others:
            return
        others.sort(reverse=True)
        for _, j in others[:self.options.link_tries]:
            other = self.keyframes[j]
            if other.segment == kf.segment:
                continue
            r, n = self._match(other, kf.descriptors, kf.orb_rays, None)  # other_from_kf
            if r is None:
                continue
            self._join(me, j, r)
            self.edges.append(_Edge(j, me, r, float(n), "link"))
            self._optimize()
            return
        self._photo_link(kf, me)

    def _photo_link(self, kf: _Keyframe, me: int) -> None:
        """`_link_segments` where ORB found no match (a sky, a blank wall): the new floating
        keyframe aligned photometrically (`PhotometricAligner.align_search`, out to half the
        frame's width about where the estimates put it: a floating stretch's pose is the
        guess it started from) to the keyframes of other stretches `_photo_nearest` names;
        a fit (correlation 0.8, unambiguous) joins the stretches only when another pair of
        keyframes of the same two stretches implies the same turn between them (within two
        finest pixels): a 70 x 40 camera's fit was seen to take a minimum 11 degrees off
        alone, and two independent fits do not agree by chance. Tried at most once in
        options.photo_loop_every frames."""
        if kf.photo is None or kf.frame - self._last_photo_link < self.options.photo_loop_every:
            return
        self._last_photo_link = kf.frame
        radius = 0.5 * self.camera.fov_x_eff
        for j in self._photo_nearest(kf.photo, kf.rotation, kf.segment):
            other = self.keyframes[j]
            fit = self.photo.align_search(other.photo, kf.photo, other.rotation.T @ kf.rotation,
                                          radius)
            if fit.rotation is None or fit.correlation < 0.8:
                continue
            pair, turn = self._segment_turn(me, j, fit.rotation)
            agreed = any(p == pair and i != me and jj != j and angle_between_rad(t, turn) <
                         2.0 * self.photo.fine_pixel_rad for p, t, i, jj in self._photo_links)
            self._photo_links.append((pair, turn, me, j))
            if agreed:
                self._join(me, j, fit.rotation)
                self.edges.append(_Edge(j, me, fit.rotation, 20.0, "link"))
                self._optimize()
                return

    def _photo_nearest(self, photo: list, pose: np.ndarray, skip_segment: int | None = None
                       ) -> list[int]:
        """The keyframes a frame (its `PhotometricAligner.images`, at world_from_camera
        `pose`) is aligned to photometrically when lost or floating: of the 10 whose axes lie
        nearest its own (not of stretch `skip_segment`), the options.photo_reloc_tries that
        would compare the most pixels with it there (a keyframe of a clipped sky compares
        few, however near)."""
        axis = pose[:, 2]
        near = sorted((j for j, k in enumerate(self.keyframes) if k.photo is not None and
                       k.segment != skip_segment and k.photo is not photo),
                      key=lambda j: -float(self.keyframes[j].rotation[:, 2] @ axis))[:10]
        counts = [self.photo.comparable(self.keyframes[j].photo, photo,
                                        self.keyframes[j].rotation.T @ pose) for j in near]
        ranked = sorted(zip(counts, near), key=lambda c: -c[0])
        return [j for c, j in ranked[:self.options.photo_reloc_tries] if c > 0]

    def _join(self, i: int, j: int, r: np.ndarray) -> None:
        """Make keyframes i and j's stretches one, given r = kf_j_from_kf_i: the
        larger-numbered stretch is turned as a whole onto the other (home is 0)."""
        kfs = self.keyframes
        a, b = kfs[i].segment, kfs[j].segment
        if a == b:
            return
        if a > b:
            delta, gone, keep = kfs[j].rotation @ r @ kfs[i].rotation.T, a, b
        else:
            delta, gone, keep = kfs[i].rotation @ r.T @ kfs[j].rotation.T, b, a
        for k in kfs:
            if k.segment == gone:
                k.rotation = delta @ k.rotation
                k.segment = keep
        if self._segment == gone:
            self._segment = keep
            self._last_rotation = delta @ self._last_rotation
        self.links += 1

    def finish(self) -> None:
        """Once, after the last frame: join what still floats. A sweep ends where it began
        (the camera comes back to the display), so a last frame that floats becomes a keyframe;
        then every floating keyframe's ORB features are tried against every keyframe of the
        other stretches (not only those its guessed axis is near: a floating stretch's pose is
        a guess until it is linked), `_link_all`."""
        if self._finished or not self.keyframes:
            return
        self._finished = True
        last = self.frames[-1] if self.frames else None
        if last is not None and last.rotation is not None and last.floating and \
                last.keyframe is not None and self.keyframes[last.keyframe].frame != last.index \
                and self._prev_grey is not None:
            kf = self._make_keyframe(last.index, self._prev_grey, last.rotation)
            kf.segment = self.keyframes[last.keyframe].segment
            self.edges.append(_Edge(last.keyframe, len(self.keyframes) - 1,
                                    last.keyframe_from_frame, float(last.inliers)))
            self.frames[-1] = replace(last, keyframe=len(self.keyframes) - 1,
                                      keyframe_from_frame=np.eye(3))
        self._link_all()

    def _link_all(self) -> None:
        """`finish`'s search. ORB matching does not depend on the poses, so every pair of a
        floating keyframe and a keyframe of another stretch is matched once (up to
        options.final_link_tries pairs). A match joins two stretches when it is strong
        (loop_min_inliers) or, down to final_min_inliers, when another pair of keyframes of the
        same two stretches implies the same turn between them within 1 degree: two independent
        matches do not agree by chance. Stronger links join first."""
        found = self._final_matches()
        if not found:
            return
        for n, i, j, r in sorted(self._agreed(found), key=lambda f: -f[0]):
            self._join(i, j, r)
            self.edges.append(_Edge(j, i, r, float(n), "link"))
        self._optimize()

    def _final_matches(self) -> list[tuple[int, int, int, np.ndarray]]:
        """`_link_all`'s ORB matches: (inliers, i, j, r = kf_j_from_kf_i) for each pair of a
        floating keyframe i and a keyframe j of another stretch that matched, within the
        budget of options.final_link_tries pairs."""
        o = self.options
        kfs = self.keyframes
        budget = o.final_link_tries
        found = []
        for i in range(len(kfs) - 1, -1, -1):
            if kfs[i].segment == 0:
                continue
            for j in range(len(kfs)):
                if kfs[j].segment == kfs[i].segment or (kfs[j].segment != 0 and j > i):
                    continue  # a floating-floating pair is tried once, from its newer end
                if budget <= 0:
                    break
                budget -= 1
                r, n = self._match(kfs[j], kfs[i].descriptors, kfs[i].orb_rays, None,
                                   min_inliers=o.final_min_inliers)
                if r is not None:
                    found.append((n, i, j, r))
        return found

    def _segment_turn(self, i: int, j: int, r: np.ndarray
                      ) -> tuple[tuple[int, int], np.ndarray]:
        """(segment pair, the turn of the first relative to the second) that a match
        r = kf_j_from_kf_i implies."""
        kfs = self.keyframes
        a, b = kfs[i].segment, kfs[j].segment
        d = kfs[j].rotation @ r @ kfs[i].rotation.T  # turns segment a onto segment b
        return ((a, b), d) if a < b else ((b, a), d.T)

    def _agreed(self, found: list) -> list:
        """The matches of `found` that join: strong ones, and weaker ones another pair of
        keyframes of the same two stretches agrees with (within 1 degree)."""
        turns = [self._segment_turn(i, j, r) for _, i, j, r in found]
        accepted = []
        for k, f in enumerate(found):
            ok = f[0] >= self.options.loop_min_inliers
            for m, g in enumerate(found):
                if ok:
                    break
                if m != k and turns[m][0] == turns[k][0] and g[1] != f[1] and g[2] != f[2] and \
                        angle_between_rad(turns[m][1], turns[k][1]) < math.radians(1.0):
                    ok = True
            if ok:
                accepted.append(f)
        return accepted

    def _optimize(self, iterations: int = 4) -> None:
        """Rotation averaging over the keyframe graph (module docstring, step 4)."""
        n = len(self.keyframes)
        if n < 2 or not self.edges:
            return
        rot = np.stack([k.rotation for k in self.keyframes])
        for _ in range(2):  # a second pass without the edges the first found inconsistent
            for _ in range(iterations):
                delta = self._averaging_step(rot, n)
                if delta is None:
                    return
                for i in range(n):
                    rot[i] = rotation_exp(delta[i]) @ rot[i]
            bad = self._inconsistent_loops(rot)
            if not bad:
                break
            self.edges = [e for e in self.edges if e not in bad]
            self.loop_closures -= len(bad)
            rot = np.stack([k.rotation for k in self.keyframes])
        shift = rot[-1] @ self.keyframes[-1].rotation.T
        for k, r in zip(self.keyframes, rot):
            k.rotation = r
        self._last_rotation = shift @ self._last_rotation

    def _inconsistent_loops(self, rot: np.ndarray) -> list[_Edge]:
        """The loop edges the rotations `rot` leave more than options.edge_reject_deg off."""
        return [e for e in self.edges if e.kind == "loop" and
                np.linalg.norm(rotation_log(rot[e.a] @ e.a_from_b @ rot[e.b].T))
                > math.radians(self.options.edge_reject_deg)]

    def _averaging_step(self, rot: np.ndarray, n: int) -> np.ndarray | None:
        """One linearized step of `_optimize`: the (n, 3) corrections w minimizing the sum
        over edges of weight |w_a - w_b + err|^2 with the anchors held, or None when the
        system is singular."""
        lap = np.zeros((n, n))
        rhs = np.zeros((n, 3))
        for e in self.edges:
            err = rotation_log(rot[e.a] @ e.a_from_b @ rot[e.b].T)
            w = e.weight
            lap[e.a, e.a] += w
            lap[e.b, e.b] += w
            lap[e.a, e.b] -= w
            lap[e.b, e.a] -= w
            # minimize w |w_a - w_b + err|^2
            rhs[e.a] -= w * err
            rhs[e.b] += w * err
        for anchor in self._anchors():
            lap[anchor, :] = 0.0
            lap[anchor, anchor] = 1.0
            rhs[anchor] = 0.0
        try:
            return np.linalg.solve(lap + 1e-9 * np.eye(n), rhs)
        except np.linalg.LinAlgError:
            return None
