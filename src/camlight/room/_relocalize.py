"""The room capture's tracker, its lost frames (camlight.room.registration): the tries in
turn when a frame cannot be tracked from the last (`_Relocalizer._lost_frame`): the
photometric recovery against the last registered frame (from the motion model's prediction,
or from a search over rotation hypotheses where the motion is not known), ORB
relocalization against the keyframes, and a floating stretch started where nothing known
is in view. `RotationTracker` (camlight.room._tracker) takes these methods from
`_Relocalizer`; their state is the tracker's.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ._keyframes import FrameRegistration, _Edge, _KeyframeGraph
from ._photometric import PhotometricFit
from ._rotations import angle_between_rad, rotation_exp, rotation_log

__all__: list[str] = []  # private: RotationTracker (camlight.room._tracker) is the API


class _Relocalizer(_KeyframeGraph):
    """The lost-frame half of `RotationTracker` (module docstring)."""

    def _lost_frame(self, index: int, g: np.ndarray) -> FrameRegistration:
        """Relocalize: first align the frame photometrically to the last registered one (the
        motion model carrying the turn over the frames skipped since), then ORB-match it
        against keyframes near the last pose, then all, then align it photometrically to the
        keyframes near where the motion would have carried it (`_photo_relocalize`);
        failing all, start a floating stretch where corners allow."""
        res = self._recover(index, g)
        if res is not None:
            return res
        elapsed = max(self._step(index, self._last_index), 1)
        drift = rotation_exp(rotation_log(self._velocity) * min(elapsed, 30))
        kps, desc = self.orb.detectAndCompute(g, None)
        orb_ok = desc is not None and len(kps) >= self.options.loop_min_inliers
        if orb_ok:
            rays = self._rays(np.array([k.pt for k in kps], np.float32))
            for j in self._relocalize_order(drift):
                res = self._relocalize(index, g, j, desc, rays, elapsed)
                if res is not None:
                    return res
        res = self._photo_relocalize(index, g, drift, elapsed)
        if res is not None:
            return res
        return self._float(index, g, drift)

    def _photo_relocalize(self, index: int, g: np.ndarray, drift: np.ndarray, elapsed: int
                          ) -> FrameRegistration | None:
        """A lost frame aligned photometrically to a keyframe (where corners are too few for
        ORB: a sky, a blank wall): the keyframes `_photo_nearest` names, each searched
        (`PhotometricAligner.align_search`) about that prediction, out to
        options.photo_search_deg a frame skipped (at most half the frame's width). Taken as
        a recovered frame's fit is: correlation 0.8 at least, unambiguous. None if none."""
        if self._photo is None:
            return None
        o = self.options
        predicted = self._last_rotation @ drift
        radius = min(math.radians(o.photo_search_deg) * elapsed, 0.5 * self.camera.fov_x_eff)
        reach = math.sqrt(2.0) * radius + self.photo.coarse_pixel_rad
        for j in self._photo_nearest(self._photo, predicted):
            kf = self.keyframes[j]
            centre = kf.rotation.T @ predicted
            fit = self.photo.align_search(kf.photo, self._photo, centre, radius)
            if fit.rotation is None or fit.correlation < 0.8 or \
                    angle_between_rad(fit.rotation, centre) > reach:
                continue
            rotation = kf.rotation @ fit.rotation
            self.photometric += 1
            self._lost = False
            self._segment = kf.segment
            new = self._make_keyframe(index, g, rotation)
            self.edges.append(_Edge(j, len(self.keyframes) - 1, fit.rotation, 20.0, "direct"))
            self._prev_grey = g
            self._velocity = rotation_exp(rotation_log(self._last_rotation.T @ rotation) /
                                          elapsed)
            self._last_rotation = rotation
            self._close_loops(new)
            return self._keep(FrameRegistration(index, new.rotation.copy(),
                                                len(self.keyframes) - 1, np.eye(3), 0,
                                                "relocalized"))
        return None

    def _recover(self, index: int, g: np.ndarray) -> FrameRegistration | None:
        """`_lost_frame`'s first try: the photometric fit to the last registered frame over a
        short gap (at most options.photo_gap frames): from the turn the motion model predicts
        when the motion was known, else (or when that fit is refused) `_search_fit`'s
        hypotheses. None when not tried or refused."""
        if self._good is None or self._photo is None:
            return None
        photo, good = self._good
        steps = self._step(index, good.index)
        if index - good.index > self.options.photo_gap or good.keyframe is None:
            return None
        if self._steady >= 2:
            guess = rotation_exp(rotation_log(self._velocity) * steps)
            fit = self.photo.align(photo, self._photo, guess)
            # a gap's turn is predicted less well, and a wrong fit is likelier: a wider
            # gate but a stricter agreement
            if fit.rotation is not None and fit.correlation >= 0.8 and \
                    angle_between_rad(fit.rotation, guess) <= \
                    math.radians(self._max_turn_deg() * (1 + 0.5 * (steps - 1))):
                return self._photometric(index, g, good, fit.rotation, "recovered", steps)
        fit = self._search_fit(photo, self._photo, steps)
        if fit.rotation is not None and fit.correlation >= 0.8:
            return self._photometric(index, g, good, fit.rotation, "recovered", steps)
        return None

    def _search_fit(self, ref: list, cur: list, steps: int) -> PhotometricFit:
        """The photometric fit of `cur` to `ref` (`steps` frames apart) from several starts
        (`PhotometricAligner.align_search`), for when a fit from the prediction alone was
        refused or the motion is not known. Known motion (two frames in a row registered):
        the grid about the prediction, out to the turn `_max_turn_deg` allows over the
        steps. Unknown (a sweep's first frames, the first after a gap): about no motion, out
        to options.photo_search_deg a frame over the steps, the prediction tried as well.
        Either reaches at most half the frame's width (beyond, the frames overlap too little
        to be compared). A fit farther from the grid's centre than its corner is refused."""
        o = self.options
        half_fov = 0.5 * self.camera.fov_x_eff
        if self._steady >= 2:
            centre = rotation_exp(rotation_log(self._velocity) * steps)
            radius = math.radians(self._max_turn_deg() * (1 + 0.5 * (steps - 1)))
            also: tuple = ()
        else:
            centre = np.eye(3)
            radius = math.radians(o.photo_search_deg) * steps
            also = (rotation_exp(rotation_log(self._velocity) * steps),)
        radius = min(radius, half_fov)
        fit = self.photo.align_search(ref, cur, centre, radius, also=also)
        reach = math.sqrt(2.0) * radius + self.photo.coarse_pixel_rad
        if fit.rotation is not None and angle_between_rad(fit.rotation, centre) > reach:
            return replace(fit, rotation=None)
        return fit

    def _relocalize_order(self, drift: np.ndarray) -> list[int]:
        """The keyframes a lost frame is ORB-matched against, in turn: those near the last
        pose and near where the last motion (`drift`) would have carried it, then a few
        others in turn (after a long gap the camera may be anywhere it has been)."""
        order: list[int] = []
        for axis in (self._last_rotation[:, 2], (self._last_rotation @ drift)[:, 2]):
            near = sorted(range(len(self.keyframes)),
                          key=lambda j: -float(self.keyframes[j].rotation[:, 2] @ axis))
            order += [j for j in near[:5] if j not in order]
        count = len(self.keyframes)
        for step in range(6):
            j = (self._relocalize_turn + step) % count
            if j not in order:
                order.append(j)
        self._relocalize_turn = (self._relocalize_turn + 6) % max(count, 1)
        return order

    def _relocalize(self, index: int, g: np.ndarray, j: int, desc: np.ndarray,
                    rays: np.ndarray, elapsed: int) -> FrameRegistration | None:
        """A lost frame registered by its ORB features' match to keyframe j (a new keyframe,
        the motion model restarted from the turn over the `elapsed` frames), or None."""
        kf = self.keyframes[j]
        r, n = self._match(kf, desc, rays, None)
        if r is None:
            return None
        rotation = kf.rotation @ r
        self._lost = False
        self._segment = kf.segment
        self._make_keyframe(index, g, rotation)
        self.edges.append(_Edge(j, len(self.keyframes) - 1, r, float(n), "reloc"))
        self._prev_grey = g
        self._velocity = rotation_exp(rotation_log(self._last_rotation.T @ rotation) / elapsed)
        self._last_rotation = rotation
        return self._keep(FrameRegistration(index, rotation, len(self.keyframes) - 1,
                                            np.eye(3), n, "relocalized"))

    def _float(self, index: int, g: np.ndarray, drift: np.ndarray) -> FrameRegistration:
        """Nothing known in view (new ground after a blank sky): start a floating stretch at
        the pose the last motion predicts, tracked as usual (or aligned photometrically, frame
        to frame) and joined to the rest when a later keyframe matches one of it by ORB or
        photometrically (`_link_segments`); never used before that. A frame with too few
        corners, or corners bunched, and too few usable pixels for the photometric alignment
        (`min_overlap` of its finest level) is skipped instead."""
        guess = self._last_rotation @ drift
        self._segment, self._next_segment = self._next_segment, self._next_segment + 1
        new = self._make_keyframe(index, g, guess)
        corners = len(new.points) >= self.options.segment_corners and self._spread(new.points)
        photo = self._photo is not None and \
            float(self._photo[-1][1].mean()) >= self.photo.min_overlap
        if not (corners or photo):
            self.keyframes.pop()
            self._segment = self.keyframes[-1].segment if self.keyframes else 0
            return self._fail(index, g, 0)
        self._lost = False
        self._prev_grey = g
        self._velocity = np.eye(3)
        self._last_rotation = guess
        self._link_segments(new)
        return self._keep(FrameRegistration(index, new.rotation.copy(), len(self.keyframes) - 1,
                                            np.eye(3), len(new.points), "floating"))
