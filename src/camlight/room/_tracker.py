"""The room capture's rotation tracker (camlight.room.registration): its settings
(`RegistrationOptions`), one frame's result (`FrameRegistration`) and `RotationTracker`, which
tracks corners frame to frame, makes keyframes, falls back on photometric alignment and
relocalization, and (through camlight.room._keyframes) closes loops over its keyframe graph.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np

from ..camera import Camera
from ..colour import SRGB_DECODE_LUT
from ._keyframes import _LK, FrameRegistration, _Edge, _Keyframe
from ._photometric import _CLIP_TRACK, PhotometricAligner, PhotometricFit
from ._relocalize import _Relocalizer
from ._rotations import angle_between_rad, ransac_rotation, rotation_exp, rotation_log

__all__ = ["FrameRegistration", "RegistrationOptions", "RotationTracker"]

#: grey code -> log linear value (floored at 1e-3, below which codes are noise)
_LOG_LUT = np.log(np.maximum(SRGB_DECODE_LUT, 1e-3)).astype(np.float32)
#: log units -> tracking-image codes (0.5 in log = 60 codes)
_HIGH_PASS_GAIN = 120.0
#: the least corner strength (OpenCV's normalized minimum eigenvalue) worth tracking: the
#: noise of a blank ceiling in the tracking frame reaches 1e-4, real corners 2e-4 to 0.1
_MIN_CORNER_EIGEN = 1.3e-4


#: the vignetting exponents c a photometric fit is tried at before the lens's is measured
#: (`RotationTracker._vignetting_fit`): none, up to a corner loss of 58% on the default
#: 62 x 48 degree camera (c = 2 is a pinhole's natural cos^4 falloff)
_VIGNETTING_TRIES = (0.0, 0.4, 0.8, 1.2, 1.6, 2.0)
#: how many photometric fits are tried at each of them (a lens's c is one for the sweep)
_VIGNETTING_VOTES = 3


def _least(xs: tuple, ys: np.ndarray) -> float:
    """Where the parabola through the least of ys (at evenly spaced xs) and its two
    neighbours is least (the end value where the least is at an end)."""
    i = int(np.argmin(ys))
    if i == 0 or i == len(xs) - 1:
        return float(xs[i])
    y0, y1, y2 = (float(v) for v in ys[i - 1:i + 2])
    curve = y0 - 2 * y1 + y2
    shift = 0.5 * (y0 - y2) / curve if curve > 0 else 0.0
    return float(xs[i] + np.clip(shift, -0.5, 0.5) * (xs[1] - xs[0]))


@dataclass(frozen=True)
class RegistrationOptions:
    """Settings of the tracker (defaults measured on the simulated sweeps, docs/room-capture.md).

    Attributes
    ----------
    track_width : width in pixels of the grey frame features are tracked on.
    corners : Shi-Tomasi corners per keyframe.
    min_inliers, min_inlier_fraction : below either, a frame is skipped.
    keyframe_tracks : a new keyframe when fewer tracks remain (or fewer than 60% of the
        keyframe's corners).
    threshold_px : RANSAC inlier threshold, in tracking pixels (converted to an angle).
    loop_axis_deg : older keyframes whose optical axis is within this (degrees) of the new
        one's are tried for loop closure.
    loop_tries : how many of them, nearest first (the home keyframe always).
    loop_gap : keyframes this close to the new one (in keyframe count) are not tried for loop
        closure (tracking links them already).
    link_tries : keyframes of other stretches, nearest in axis first, that a new keyframe is
        ORB-matched against to join a floating stretch.
    final_link_tries : ORB matches `RotationTracker.finish` may try to join floating stretches.
    final_min_inliers : the least inliers of such a match it takes when another confirms it.
    segment_corners : the fewest corners a new floating stretch's first keyframe needs.
    orb_features : ORB features per keyframe.
    loop_min_inliers : the least inliers of a loop-closure or ORB match.
    edge_reject_deg : a loop edge that disagrees with the optimized graph by more than this
        (degrees) is dropped as a false match.
    photo_width : width in pixels of the photometric alignment's finest level (its pyramid
        has up to three levels, each half the next).
    photo_min_correlation : the least correlation of a photometric fit (frame to frame).
    photo_sd_px : the largest standard deviation of a photometric fit's angles, in pixels of
        its finest level (converted to an angle): above it the images do not fix the
        rotation and the frame is skipped.
    photo_gap : after this many skipped frames the photometric recovery (against the last
        registered frame, the motion model predicting the turn) is no longer tried.
    photo_loop_every : photometric loop closures are tried at most once in this many frames.
    photo_max_turn_deg : a photometric fit farther than this (degrees, per frame since the
        last registered one) from the motion model's prediction is refused: a hand does not
        change its turn that fast, a biased fit does.
    photo_primary_width : cameras narrower than this (pixels) are registered photometrically
        first (a few dozen pixels hold too few corners to track).
    photo_search_deg : where the motion is not known (a sweep's first frames, the first
        after a gap) or a fit from the prediction was refused, the photometric fit is started
        from a grid of turns out to this many degrees a frame (a hand turning at up to
        360 degrees/s, at 30 frames/s), `PhotometricAligner.align_search`.
    photo_reloc_tries : keyframes a lost frame is aligned to photometrically, nearest the
        predicted and the last pose first.
    vignetting : the camera's vignetting exponent c (`PhotometricAligner.falloff`) when
        known (e.g. from a camera file), or None to measure it from the tracked frames.
    seed : seeds the RANSAC samples.
    """

    track_width: int = 320
    corners: int = 200
    min_inliers: int = 12
    min_inlier_fraction: float = 0.4
    keyframe_tracks: int = 90
    threshold_px: float = 1.5
    loop_axis_deg: float = 30.0
    loop_tries: int = 3
    loop_gap: int = 4
    link_tries: int = 4
    final_link_tries: int = 800
    final_min_inliers: int = 15
    segment_corners: int = 40
    orb_features: int = 400
    loop_min_inliers: int = 25
    edge_reject_deg: float = 3.0
    photo_width: int = 80
    photo_min_correlation: float = 0.6
    photo_sd_px: float = 0.12
    photo_gap: int = 15
    photo_loop_every: int = 5
    photo_max_turn_deg: float = 3.0
    photo_primary_width: int = 160
    photo_search_deg: float = 12.0
    photo_reloc_tries: int = 2
    vignetting: float | None = None
    seed: int = 0


class RotationTracker(_Relocalizer):
    """Registers frames one at a time (`add`), then `rotations()` gives the refined rotation
    of every frame (loop closures applied). See the module docstring.

    Parameters
    ----------
    camera : the webcam (its orientation is ignored: the first frame is the home pose).
    options : the tracker's settings (default `RegistrationOptions()`).
    decode : (256,) the camera's codes -> linear values (`ResponseCurve.table`) the
        photometric alignment decodes by; None: sRGB. (The tracking frames are high-passed
        log luminance read as sRGB: what they track is edges, not levels.)
    """

    def __init__(self, camera: Camera, options: RegistrationOptions | None = None, *,
                 decode: np.ndarray | None = None):
        self.options = options or RegistrationOptions()
        o = self.options
        home = replace(camera, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
        tw = int(min(o.track_width, camera.width))
        th = max(int(round(camera.height * tw / camera.width)), 2)
        self.camera = home
        self.track_camera = home.with_size(tw, th)
        self.track_size = (tw, th)
        # threshold as an angle: one tracking pixel at the image centre
        self.threshold_rad = o.threshold_px * camera.fov_x_eff / tw
        self._blur_px = max(tw / 50.0, 1.0)
        self._min_distance = max(tw / 60.0, 3.0)
        self._erode = np.ones((5, 5), np.uint8)
        self._trackable: np.ndarray | None = None
        self._velocity = np.eye(3)  # prev_from_frame over one frame: the motion predicted
        self._times: list[int] = []  # each added frame's time, in frames since the first
        self.rng = np.random.default_rng(o.seed)
        # small patches and a low FAST threshold: a 320-pixel frame of a room has few strong
        # corners, and the default 31-pixel patch leaves out a fifth of the frame
        self.orb = cv2.ORB_create(nfeatures=o.orb_features, fastThreshold=5, edgeThreshold=11,
                                  patchSize=15)
        self.matcher = cv2.BFMatcher(cv2.NORM_HAMMING)
        self.keyframes: list[_Keyframe] = []
        self.edges: list[_Edge] = []
        self.frames: list[FrameRegistration] = []
        self._prev_grey: np.ndarray | None = None
        self._tracks: np.ndarray | None = None   # (k, 2) positions in the previous frame
        self._track_ids: np.ndarray | None = None  # indices into the keyframe's points
        self._last_rotation = np.eye(3)
        self._lost = False
        self._prev_result: FrameRegistration | None = None
        self._last_index = 0
        self._relocalize_turn = 0
        self._segment = 0
        self._next_segment = 1
        self.loop_closures = 0
        self.links = 0
        self._finished = False
        pw = int(min(o.photo_width, camera.width))
        self.photo = PhotometricAligner(home, finest_width=pw, min_correlation=
                                        o.photo_min_correlation,
                                        max_sd_deg=math.degrees(o.photo_sd_px *
                                                                camera.fov_x_eff / pw),
                                        decode=decode)
        self.photo.vignetting = o.vignetting or 0.0
        self._vignetting_sums = [0.0, 0.0]
        self._vignetting_measured = False  # by the tracked features (`_measure_vignetting`)
        self._vignetting_votes = 0  # photometric fits tried at every c (`_vignetting_fit`)
        self._vignetting_residuals = np.zeros(len(_VIGNETTING_TRIES))
        self._photo: list | None = None        # this frame's pyramid
        self._prev_photo: list | None = None   # the previous frame's
        self._good: tuple[list, FrameRegistration] | None = None  # the last registered frame
        self._last_photo_loop = -10**9
        self._last_photo_link = -10**9
        self._photo_links: list = []  # photometric links awaiting a second that agrees
        self._steady = 0  # frames registered in a row, up to the last
        self.photometric = 0

    # -- inputs ----------------------------------------------------------------------------

    def grey(self, codes_rgb: np.ndarray) -> np.ndarray:
        """The tracking frame of 8-bit RGB codes (H, W, 3): (th, tw) uint8.

        Also records which of its pixels are far enough from clipping to track.

        The grey codes, area-averaged to the tracking size, are turned into log luminance and
        high-passed (minus a Gaussian blur of a fiftieth of the width): a change of exposure
        multiplies the luminance, so it adds a constant to its log, which the high-pass
        removes. Lucas-Kanade assumes constant brightness; the auto exposure of a turning
        webcam changes it by up to 10% from one frame to the next, which biased plain grey
        tracks by half a pixel on the simulated sweeps and this removes.

        Parameters
        ----------
        codes_rgb : (H, W, 3) uint8 sRGB codes, RGB order.

        Returns
        -------
        (th, tw) uint8 : 128 + 120 x (high-passed log luminance), clipped to [0, 255].
        """
        codes_rgb = np.ascontiguousarray(codes_rgb)
        if codes_rgb.shape[1::-1] != self.track_size:
            codes_rgb = cv2.resize(codes_rgb, self.track_size, interpolation=cv2.INTER_AREA)
        g = cv2.cvtColor(codes_rgb, cv2.COLOR_RGB2GRAY)
        # corners on the edge of a clipped region move when the exposure changes: not tracked
        unclipped = cv2.inRange(codes_rgb, (0, 0, 0), (_CLIP_TRACK,) * 3)
        self._trackable = cv2.erode(unclipped, self._erode) > 0
        log = _LOG_LUT[g]
        # the wide blur on a quarter-size copy (a sixth of the time, the same low-pass)
        tw, th = self.track_size
        small = cv2.resize(log, (max(tw // 4, 1), max(th // 4, 1)), interpolation=cv2.INTER_AREA)
        low = cv2.resize(cv2.GaussianBlur(small, (0, 0), self._blur_px / 4), (tw, th),
                         interpolation=cv2.INTER_LINEAR)
        high = log - low
        return np.clip(high * _HIGH_PASS_GAIN + 128.0, 0, 255).astype(np.uint8)

    def _rays(self, points: np.ndarray) -> np.ndarray:
        """Camera rays (k, 3) of tracking-pixel points (k, 2) (x = col, y = row)."""
        p = np.asarray(points, np.float64).reshape(-1, 2)
        return self.track_camera.pixel_to_direction(p[:, 1], p[:, 0])

    # -- keyframes -------------------------------------------------------------------------

    def _make_keyframe(self, index: int, grey: np.ndarray, rotation: np.ndarray) -> _Keyframe:
        o = self.options
        mask = None if self._trackable is None else self._trackable.astype(np.uint8)
        pts = cv2.goodFeaturesToTrack(grey, o.corners, 1e-4, self._min_distance, blockSize=5,
                                      mask=mask)
        pts = np.zeros((0, 2), np.float32) if pts is None else pts.reshape(-1, 2)
        if len(pts):  # an absolute floor: on a blank wall the "best" corners are sensor noise
            eig = cv2.cornerMinEigenVal(grey, 5)
            at = np.round(pts).astype(np.intp)
            pts = pts[eig[at[:, 1], at[:, 0]] >= _MIN_CORNER_EIGEN]
        kps, desc = self.orb.detectAndCompute(grey, None)
        orb_pts = np.array([k.pt for k in kps], np.float32).reshape(-1, 2)
        kf = _Keyframe(index, grey, pts, self._rays(pts), self._rays(orb_pts), desc,
                       rotation.copy(), self._segment, self._photo)
        self.keyframes.append(kf)
        self._tracks = pts.copy()
        self._track_ids = np.arange(pts.shape[0])
        return kf

    # -- frames ----------------------------------------------------------------------------

    def add(self, codes_rgb: np.ndarray | None = None, *, grey: np.ndarray | None = None,
            steps: int = 1) -> FrameRegistration:
        """Register the next frame (8-bit RGB codes, or its tracking grey frame).

        Parameters
        ----------
        codes_rgb : (H, W, 3) uint8 sRGB codes, RGB order (ignored when `grey` is given).
        grey : the frame's `grey` tracking frame, when already made.
        steps : the frame intervals since the frame added before it (1: the next frame; 2
            where a bracket's darker frame between them was not registered): the motion
            model carries the turn over all of them, and the searches reach as far.

        Returns
        -------
        FrameRegistration : the first frame is the home pose (identity rotation).
        """
        index = len(self.frames)
        if steps < 1 or steps != int(steps):
            raise ValueError(f"expected a whole number of frame intervals >= 1, got {steps}")
        self._times.append(self._times[-1] + int(steps) if self._times else 0)
        g = self.grey(codes_rgb) if grey is None else grey
        self._prev_photo = self._photo
        self._photo = self.photo.images(codes_rgb) if grey is None else None
        if not self.keyframes:
            kf = self._make_keyframe(index, g, np.eye(3))
            self._prev_grey = g
            res = self._keep(FrameRegistration(index, np.eye(3), 0, np.eye(3), len(kf.points),
                                               "home"))
            self.frames.append(res)
            return res
        res = self._lost_frame(index, g) if self._lost else self._track(index, g)
        self.frames.append(res)
        return res

    def _track(self, index: int, g: np.ndarray) -> FrameRegistration:
        o = self.options
        if self._tracks is None or len(self._tracks) < o.min_inliers or \
                self.camera.width < o.photo_primary_width:
            return self._direct(index, g, 0)
        res, n = self._track_features(index, g, self._predicted(self._step(index)))
        return self._direct(index, g, n) if res is None else res

    def _step(self, index: int, since: int | None = None) -> int:
        """Frame intervals between added frame `since` (default: the one before `index`)
        and frame `index`: their index difference unless frames between were not added."""
        since = index - 1 if since is None else since
        return self._times[index] - self._times[since]

    def _predicted(self, steps: int) -> np.ndarray:
        """The motion model's turn (prev_from_frame) over `steps` frame intervals."""
        return self._velocity if steps == 1 else \
            rotation_exp(rotation_log(self._velocity) * steps)

    def _per_frame(self, turn: np.ndarray, steps: int) -> np.ndarray:
        """A turn measured over `steps` frame intervals as the motion model's turn per one."""
        return turn if steps == 1 else rotation_exp(rotation_log(turn) / steps)

    def _track_features(self, index: int, g: np.ndarray, velocity: np.ndarray
                        ) -> tuple[FrameRegistration | None, int]:
        """Track the keyframe's corners into this frame (Lucas-Kanade from where `velocity`,
        prev_from_frame, puts them; checked backward) and fit the rotation by RANSAC: the
        frame's result (a new keyframe when few tracks remain), or None and the inlier count
        when the tracks do not fix it."""
        o = self.options
        kf = self.keyframes[-1]
        kf_i = len(self.keyframes) - 1
        p0 = self._tracks.reshape(-1, 1, 2)
        prev_rot = self._last_rotation
        predicted = prev_rot @ velocity
        rows, cols, _ = self.track_camera.direction_to_pixel(
            kf.rays[self._track_ids] @ (predicted.T @ kf.rotation).T)
        guess = np.stack([cols, rows], axis=-1).astype(np.float32).reshape(-1, 1, 2)
        p1, st, _ = cv2.calcOpticalFlowPyrLK(self._prev_grey, g, p0, guess,
                                             flags=cv2.OPTFLOW_USE_INITIAL_FLOW, **_LK)
        p0b, stb, _ = cv2.calcOpticalFlowPyrLK(g, self._prev_grey, p1, p0.copy(),
                                               flags=cv2.OPTFLOW_USE_INITIAL_FLOW, **_LK)
        fb = np.linalg.norm((p0b - p0).reshape(-1, 2), axis=1)
        ok = (st.ravel() == 1) & (stb.ravel() == 1) & (fb < 1.0)
        tw, th = self.track_size
        p1 = p1.reshape(-1, 2)
        ok &= (p1[:, 0] >= 0) & (p1[:, 0] <= tw - 1) & (p1[:, 1] >= 0) & (p1[:, 1] <= th - 1)
        if self._trackable is not None:
            at = np.clip(np.round(p1), 0, [tw - 1, th - 1]).astype(np.intp)
            ok &= self._trackable[at[:, 1], at[:, 0]]
        ids = self._track_ids[ok]
        pts = p1[ok]
        if len(pts) < o.min_inliers:
            return None, len(pts)
        r, inl = ransac_rotation(self._rays(pts), kf.rays[ids], self.threshold_rad, self.rng)
        n = int(np.count_nonzero(inl))
        if r is None or n < o.min_inliers or n < o.min_inlier_fraction * len(pts) or \
                not self._spread(pts[inl]):
            return None, n
        makes_keyframe = n < min(o.keyframe_tracks, 0.6 * len(kf.points))
        if makes_keyframe and n < 2 * o.min_inliers and \
                not self._images_agree(prev_rot.T @ kf.rotation @ r):
            return None, n
        self._tracks, self._track_ids = pts[inl], ids[inl]
        self._prev_grey = g
        rotation = kf.rotation @ r
        turn = prev_rot.T @ rotation  # over this step's frame intervals
        self._velocity = self._per_frame(turn, self._step(index))
        self._measure_vignetting(turn)
        self._last_rotation = rotation
        if makes_keyframe:
            new = self._make_keyframe(index, g, rotation)
            self.edges.append(_Edge(kf_i, len(self.keyframes) - 1, r, float(n)))
            self._close_loops(new)
            return self._keep(FrameRegistration(index, new.rotation.copy(),
                                                len(self.keyframes) - 1, np.eye(3), n,
                                                "keyframe")), n
        return self._keep(FrameRegistration(index, rotation, kf_i, r, n, "tracked")), n

    def _images_agree(self, prev_from_cur: np.ndarray) -> bool:
        """Whether a turn measured by the few tracked corners (under twice
        options.min_inliers) that make a new keyframe (the frame later ones are measured
        from) stands against the images: the photometric fit started from it may move at
        most one pixel of its finest level (its own deviation is under a tenth of one, the
        corners' under a third of a tracking pixel). A dozen corners on foliage, tracked
        across a fast turn, were seen to agree on a turn 2 degrees off. Not asked of more
        corners: before the vignetting is measured the images are the biased ones (checking
        every keyframe under options.keyframe_tracks let a realistic camera's biased fits
        replace its corners at the start of blender_sunset's sweep, 45 degrees off at the
        end). True when there are no images to ask or the images do not fix the turn."""
        if self._photo is None or self._prev_photo is None:
            return True
        fit = self.photo.align(self._prev_photo, self._photo, prev_from_cur)
        return fit.rotation is None or \
            angle_between_rad(fit.rotation, prev_from_cur) <= self.photo.fine_pixel_rad

    def _spread(self, points: np.ndarray) -> bool:
        """Whether tracked points constrain all three angles: a small cluster (the last
        corners on a blank ceiling) leaves the roll about it free, and such fits were seen
        wrong by 4 degrees. The points' spread must reach a tenth of the frame each way."""
        if len(points) >= 60:
            return True
        tw, th = self.track_size
        sd = points.std(axis=0)
        return bool(sd[0] >= 0.1 * tw and sd[1] >= 0.1 * th)

    def _keep(self, res: FrameRegistration) -> FrameRegistration:
        if self._segment != 0 and not res.floating:
            res = replace(res, floating=True)
        self._steady = self._steady + 1 if res.index == self._last_index + 1 else 1
        self._prev_result = res
        self._last_index = res.index
        if self._photo is not None and res.rotation is not None:
            self._good = (self._photo, res)
        return res

    def _measure_vignetting(self, prev_from_cur: np.ndarray) -> None:
        """Add the evidence of this frame and the previous one (`prev_from_cur`, their turn
        measured by the tracked features) to the running estimate of the vignetting, unless
        it was given."""
        if self.options.vignetting is not None or self._photo is None or \
                self._prev_photo is None:
            return
        num, den = self.photo.vignetting_evidence(self._prev_photo, self._photo,
                                                  prev_from_cur)
        sums = self._vignetting_sums
        sums[0] += num
        sums[1] += den
        # a few frames' worth of overlap before it is used
        if sums[1] > 3.0 * len(self.photo.rays[-1]) * 1e-3:
            self.photo.vignetting = float(np.clip(sums[0] / sums[1], 0.0, 3.0))
            self._vignetting_measured = True

    def _direct(self, index: int, g: np.ndarray, n: int) -> FrameRegistration:
        """Fallback when too few corners track (a sky, a blank wall, blur, noise): align the
        previous frame's log-luminance pyramid to this one's (`PhotometricAligner`),
        starting from the constant angular velocity the last frames had, and where that fit
        is refused, the motion is not yet known or the turn per frame exceeds the gate
        (options.photo_max_turn_deg), from several hypotheses (`_search_fit`).
        A fit the images do not support is refused and the frame skipped. The frame then
        becomes a keyframe."""
        prev = self._prev_result
        if prev is None or prev.rotation is None or prev.keyframe is None or \
                self._prev_photo is None or self._photo is None:
            return self._fail(index, g, n)
        steps = self._step(index)
        fit, searched = self._vignetting_fit(steps)
        if fit.rotation is None:
            return self._fail(index, g, n)
        # the search found a turn the prediction missed (a sweep's start, a sudden turn): the
        # corners, tracked from there, measure it finer where they can
        if searched and self._tracks is not None and \
                len(self._tracks) >= self.options.min_inliers and \
                self.camera.width >= self.options.photo_primary_width:
            res, _ = self._track_features(index, g, fit.rotation)
            if res is not None:
                return res
        return self._photometric(index, g, prev, fit.rotation, "direct", steps)

    def _direct_fit(self, steps: int) -> tuple[PhotometricFit, bool]:
        """`_direct`'s fit of the previous frame's pyramid to this one's, `steps` frame
        intervals apart: from the motion model's prediction, or where that is refused or the
        turn is faster than the gate, from `_search_fit`'s hypotheses (the second value
        True)."""
        predicted = self._predicted(steps)
        fit = self.photo.align(self._prev_photo, self._photo, predicted)
        speed = math.degrees(float(np.linalg.norm(rotation_log(self._velocity))))
        # faster than the gate: the prediction may miss by more than a coarsest pixel, and a
        # fit from it was seen to settle 5 degrees off (correlation 0.98) on a 3 s sweep
        if self._plausible(fit, predicted, steps) and speed <= self.options.photo_max_turn_deg:
            return fit, False
        return self._search_fit(self._prev_photo, self._photo, steps), True

    def _vignetting_fit(self, steps: int) -> tuple[PhotometricFit, bool]:
        """`_direct_fit` at the vignetting known, or where it is not yet (none given, too
        few tracked features to measure it), measured from the photometric fits themselves.
        Two frames of one lens share its falloff, so a fit that assumes none is drawn toward
        no turn at all, and on a smooth sky the Gauss-Newton fits the falloff alongside only
        weakly: a realistic camera's sunset sweep, registered at c = 0 from its start,
        ended 53 degrees off, while the residual of its frames 1-2 was least at the lens's
        own c (0.019 at 0.8 against 0.035 at 0; the turn 0.08 degrees off the truth against
        1.0). So the first _VIGNETTING_VOTES frames registered photometrically are each fitted
        at every c of _VIGNETTING_TRIES; their squared residuals, summed over the frames
        where every c gave a fit, find c (the parabola through the least sum and its two
        neighbours), the frame is fitted there, and once the votes are in, that c is the
        running estimate until the tracked features measure one."""
        if self.options.vignetting is not None or self._vignetting_measured or \
                self._vignetting_votes >= _VIGNETTING_VOTES:
            return self._direct_fit(steps)
        fits = []
        for c in _VIGNETTING_TRIES:
            self.photo.vignetting = c
            fits.append(self._direct_fit(steps))
        if all(f.rotation is not None for f, _ in fits):
            self._vignetting_residuals += np.array([f.residual ** 2 for f, _ in fits])
            self._vignetting_votes += 1
        self.photo.vignetting = _least(_VIGNETTING_TRIES, self._vignetting_residuals) \
            if self._vignetting_votes else 0.0
        found = self._direct_fit(steps)
        if found[0].rotation is None:  # the best c tried, if any was accepted
            found = min(fits, key=lambda f: f[0].residual if f[0].rotation is not None
                        else math.inf)
        if self._vignetting_votes < _VIGNETTING_VOTES:
            self.photo.vignetting = 0.0
        return found

    def _plausible(self, fit: PhotometricFit, predicted: np.ndarray, steps: int = 1) -> bool:
        """Whether a fit from the motion model's prediction over `steps` frame intervals
        (`predicted`) is taken: accepted by the aligner, and within `_max_turn_deg` of the
        prediction (widened over several intervals as a recovered gap's is)."""
        if fit.rotation is None:
            return False
        off = math.degrees(angle_between_rad(fit.rotation, predicted))
        if off > self._max_turn_deg() * (1 + 0.5 * (steps - 1)):
            # a fast sweep changes its turn by more where its nods begin: a fit up to three
            # quarters of the turn per frame away is taken when the images agree closely
            speed = math.degrees(float(np.linalg.norm(rotation_log(predicted))))
            if self._steady < 2 or off > 0.75 * speed or fit.correlation < 0.95:
                return False
        return True

    def _max_turn_deg(self) -> float:
        """How far a photometric fit may lie from the motion model's prediction: the option
        once the motion is known (two frames in a row registered), 5 degrees before
        (the first frame of a sweep, the first after a gap). Widened with the sweep's speed
        it let a 5 s sweep of pmndrs_park take a fit 11 degrees off; at 3 degrees a 5 s sweep
        of blender_sunrise loses most of its frames where its nods begin (measured,
        docs/room-capture.md)."""
        return self.options.photo_max_turn_deg if self._steady >= 2 else 5.0

    def _photometric(self, index: int, g: np.ndarray, prev: FrameRegistration,
                     prev_from_cur: np.ndarray, status: str, steps: int = 1
                     ) -> FrameRegistration:
        """Register a frame `steps` frames after `prev` at prev_from_cur: a new keyframe,
        an edge from prev's keyframe, loop closures tried."""
        self.photometric += 1
        kf_prev = prev.keyframe
        rotation = self.keyframes[kf_prev].rotation @ prev.keyframe_from_frame @ prev_from_cur
        self._velocity = rotation_exp(rotation_log(prev_from_cur) / max(steps, 1))
        self._last_rotation = rotation
        self._prev_grey = g
        self._lost = False
        self._segment = self.keyframes[kf_prev].segment
        new = self._make_keyframe(index, g, rotation)
        self.edges.append(_Edge(kf_prev, len(self.keyframes) - 1,
                                prev.keyframe_from_frame @ prev_from_cur, 20.0, "direct"))
        self._close_loops(new)
        return self._keep(FrameRegistration(index, new.rotation.copy(), len(self.keyframes) - 1,
                                            np.eye(3), 0, status))

    def _fail(self, index: int, g: np.ndarray, n: int) -> FrameRegistration:
        self._lost = True
        self._prev_result = None
        self._prev_grey = g
        return FrameRegistration(index, None, None, None, n, "skipped")

    # -- results ---------------------------------------------------------------------------

    def rotations(self) -> list[np.ndarray | None]:
        """world_from_camera of every frame added, with the refined keyframes (None: skipped,
        or in a stretch never linked to the home pose); runs `finish` first.

        Returns
        -------
        list of (3, 3) float64 or None : one per frame, in order.
        """
        self.finish()
        self._optimize()
        out = []
        for f in self.frames:
            if f.rotation is None or f.keyframe is None or \
                    self.keyframes[f.keyframe].segment != 0:
                out.append(None)
            else:
                out.append(self.keyframes[f.keyframe].rotation @ f.keyframe_from_frame)
        return out

    @property
    def vignetting(self) -> float:
        """The vignetting exponent c the photometric alignment uses: the one given
        (options.vignetting), or the one measured from the tracked frames so far (0 until
        enough overlap was seen)."""
        return self.photo.vignetting

    @property
    def skipped(self) -> int:
        """The number of frames added that were skipped (no rotation)."""
        return sum(1 for f in self.frames if f.rotation is None)
