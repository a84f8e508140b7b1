"""Orientation from video alone: each frame's rotation relative to the first (the home pose),
for a webcam pivoting in place (docs/room-capture.md).

Model. With pure rotation, a world direction seen at camera ray r_i in frame i is seen at
r_j = R_ji r_i in frame j, whatever the scene's depth; rays come from the known intrinsics of
`Camera` (any model, mirrored feeds included), so there is no homography to decompose and a
wide or equidistant camera works the same way. world_from_camera of frame i is R_i, R_0 = I.

Method (a keyframe tracker with loop closure, after the rotation-only mosaicking of Szeliski
and Shum 1997, "Creating full view panoramic image mosaics and environment maps"):

1. Track corners (Shi-Tomasi) of the current keyframe from frame to frame with pyramidal
   Lucas-Kanade on a downscaled grey frame, checked forward and backward.
2. Fit keyframe_from_frame to the tracked rays with RANSAC over minimal two-ray rotations and
   a weighted Kabsch (SVD) refit on the inliers. A frame with too few inliers, or too small an
   inlier fraction, is *skipped* (counted, never stitched): blur, a blank wall, a hand in front.
3. When too few tracks survive, the frame becomes a keyframe: fresh corners, and ORB features
   for matching. Each new keyframe is matched (ORB, Hamming, ratio test, the same RANSAC)
   against the older keyframes whose optical axes lie near its own - the first frame when the
   camera comes home - and every accepted match is one more edge of the keyframe graph.
4. Rotation averaging over the graph (Gauss-Newton on so(3), the home keyframe fixed, edges
   weighted by their inliers; an edge that disagrees with the rest by more than a few degrees
   is dropped as a false match) closes the drift; a frame's rotation is its keyframe's
   times its own measured keyframe_from_frame.
5. After a skipped stretch, tracking restarts by matching the frame's ORB features against the
   keyframes near the last pose (and then all of them).

Shapes: rays (..., 3) unit vectors in the camera frame (docs/conventions.md: a camera at the
home pose is the world frame, looking along +z); rotations (3, 3) float64.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np

from ..camera import Camera
from ..colour import SRGB_DECODE_LUT

__all__ = [
    "FrameRegistration",
    "PhotometricAligner",
    "PhotometricFit",
    "RegistrationOptions",
    "RotationTracker",
    "angle_between_rad",
    "kabsch_rotation",
    "ransac_rotation",
    "rotation_exp",
    "rotation_log",
    "vignetting_falloff",
]


# ----------------------------------------------------------------------------------------------
# rotation algebra


def rotation_log(r: np.ndarray) -> np.ndarray:
    """The axis-angle vector (3,) (radians) of a rotation matrix (3, 3).

    Parameters
    ----------
    r : (3, 3) rotation matrix.

    Returns
    -------
    (3,) float64 : the unit axis times the angle in radians, in [0, pi] (OpenCV's Rodrigues).
    """
    vec, _ = cv2.Rodrigues(np.asarray(r, np.float64))
    return vec.ravel()


def rotation_exp(w: np.ndarray) -> np.ndarray:
    """The rotation matrix (3, 3) of an axis-angle vector (3,) (radians).

    Parameters
    ----------
    w : (3,) axis times angle, radians (right-handed: counter-clockwise about the axis seen
        from its tip).

    Returns
    -------
    (3, 3) float64 rotation; `rotation_log` inverts it for angles below pi.

    Examples
    --------
    A quarter turn about +y takes +z to +x (a positive yaw, docs/conventions.md):

    >>> r = rotation_exp([0.0, np.pi / 2, 0.0])
    >>> (r @ [0.0, 0.0, 1.0]).round(6).tolist(), round(angle_between_rad(np.eye(3), r), 6)
    ([1.0, 0.0, 0.0], 1.570796)
    """
    mat, _ = cv2.Rodrigues(np.asarray(w, np.float64).reshape(3, 1))
    return mat


def angle_between_rad(a: np.ndarray, b: np.ndarray) -> float:
    """The angle of the rotation a^T b, radians (how far apart two orientations are).

    Parameters
    ----------
    a, b : (3, 3) rotations.

    Returns
    -------
    float : the angle in [0, pi], radians.
    """
    c = (np.trace(np.asarray(a).T @ np.asarray(b)) - 1.0) / 2.0
    return math.acos(float(np.clip(c, -1.0, 1.0)))


def kabsch_rotation(a: np.ndarray, b: np.ndarray, weights: np.ndarray | None = None
                    ) -> np.ndarray:
    """The rotation R (3, 3) minimizing sum w |R a_k - b_k|^2 over rays a, b (k, 3).

    Kabsch's SVD solution, about the origin (rays, not points): H = sum w a b^T = U S V^T,
    R = V diag(1, 1, det(V U^T)) U^T. Batched: a, b (m, k, 3) give (m, 3, 3).

    Parameters
    ----------
    a, b : (k, 3) or (m, k, 3) matched unit rays, b ~ R a.
    weights : (k,) or (m, k) non-negative weights, or None for 1.

    Returns
    -------
    (3, 3) or (m, 3, 3) float64 rotation (a proper rotation: det +1).
    """
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    if weights is not None:
        a = a * np.asarray(weights, np.float64)[..., None]
    h = np.swapaxes(a, -1, -2) @ b
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.swapaxes(vt, -1, -2) @ np.swapaxes(u, -1, -2)))
    d = np.where(d == 0, 1.0, d)
    fix = np.ones(h.shape[:-2] + (3,))
    fix[..., 2] = d
    return np.swapaxes(vt, -1, -2) @ (fix[..., :, None] * np.swapaxes(u, -1, -2))


def ransac_rotation(a: np.ndarray, b: np.ndarray, threshold_rad: float,
                    rng: np.random.Generator, iterations: int = 40
                    ) -> tuple[np.ndarray | None, np.ndarray]:
    """A robust rotation with b ~ R a for matched rays a, b (k, 3): (R or None, inlier mask).

    Minimal samples of two rays (one rotation each, batched), the hypothesis with the most rays
    within `threshold_rad` kept, then refitted on its inliers twice (Kabsch).

    Parameters
    ----------
    a, b : (k, 3) matched unit rays.
    threshold_rad : the inlier threshold: the angle between R a and b, radians.
    rng : draws the minimal samples.
    iterations : minimal samples drawn (pairs of one ray twice are dropped).

    Returns
    -------
    rotation : (3, 3) float64 R, or None with fewer than 3 rays or 3 inliers.
    inliers : (k,) bool, the rays within the threshold of the result.
    """
    k = a.shape[0]
    if k < 3:
        return None, np.zeros(k, bool)
    pick = rng.integers(0, k, size=(iterations, 2))
    pick = pick[pick[:, 0] != pick[:, 1]]
    if pick.size == 0:
        return None, np.zeros(k, bool)
    hyp = kabsch_rotation(a[pick], b[pick])                      # (m, 3, 3)
    pred = np.einsum("mij,kj->mki", hyp, a)                       # (m, k, 3)
    cos_t = math.cos(threshold_rad)
    score = (np.einsum("mki,ki->mk", pred, b) > cos_t)
    best = int(np.argmax(score.sum(axis=1)))
    inliers = score[best]
    if np.count_nonzero(inliers) < 3:
        return None, inliers
    r = hyp[best]
    for _ in range(2):
        r = kabsch_rotation(a[inliers], b[inliers])
        inliers = np.einsum("ij,kj->ki", r, a).__mul__(b).sum(axis=1) > cos_t
        if np.count_nonzero(inliers) < 3:
            return None, inliers
    return r, inliers


# ----------------------------------------------------------------------------------------------
# photometric alignment


def vignetting_falloff(camera: Camera, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """f = log(1 + x^2 + y^2) at pixels of `camera`, (x, y) the lens's normalized image
    coordinates (x = p tan(fov_x / 2) for a pinhole, p in [-1, 1] across the frame): a
    vignetting V = exp(-c f) = (1 + x^2 + y^2)^-c is cos^(2c) of the angle off the axis for a
    pinhole, the family camlight.capture.CameraEffects simulates.

    Parameters
    ----------
    camera : the camera (any frame size: the coordinates are the lens's).
    rows, cols : (...) pixel coordinates.

    Returns
    -------
    (...) float64 f >= 0 (0 at the image centre).

    Examples
    --------
    >>> cam = Camera.from_degrees(4, 2, 90.0, 45.0)
    >>> round(float(vignetting_falloff(cam, np.array(0.5), np.array(1.5))), 12)
    0.0
    """
    return PhotometricAligner._falloff_at(camera, rows, cols)[0]


@dataclass(frozen=True)
class PhotometricFit:
    """What `PhotometricAligner.align` found.

    Attributes
    ----------
    rotation : (3, 3) ref_from_cur, or None when the fit is refused (see `ok`).
    overlap : the fraction of the current frame's pixels compared (inside the reference, not
        clipped or black in either).
    correlation : the normalized cross-correlation of the aligned images over the overlap.
    sd_deg : the largest standard deviation of the fitted angles (degrees), from the
        residuals' variance and the fit's normal equations: how well the images constrain
        the rotation (a blank wall or a sky of one gradient leaves an angle free).
    iterations : Gauss-Newton steps taken, all levels together.
    vignetting : the fitted vignetting exponent c (`PhotometricAligner.falloff`).
    """

    rotation: np.ndarray | None
    overlap: float
    correlation: float
    sd_deg: float
    iterations: int
    vignetting: float = 0.0


@dataclass
class _AlignState:
    """The running estimate of one `PhotometricAligner.align`: the rotation r, the exposure
    offset b, the vignetting c, the steps taken, the last (overlap, correlation, sd in
    radians), and the overlap of a refused step."""

    r: np.ndarray
    b: float
    c: float
    steps: int = 0
    stats: tuple[float, float, float] = (0.0, 0.0, math.inf)
    refused: float = 0.0


class PhotometricAligner:
    """Rotation-only direct alignment of two frames of one camera, on a small pyramid of
    log-luminance images (the frames' whole pixels, where features are few: a sky, a wall,
    blur, noise).

    Model. The current frame's pixel ray d is seen in the reference frame along R d; with the
    images' log luminance I and the lens's vignetting V = exp(-c f) (`falloff`),
    I_ref(pi(R d)) + c f(pi(R d)) = I_cur(d) + c f(d) + b, where b is the difference of the
    two exposures in log units (an auto exposure multiplies the radiance, which adds to its
    log). R = ref_from_cur, b and c are fitted by Gauss-Newton (c, the camera's own, pulled
    weakly toward `vignetting`, the caller's running estimate), R updated as R exp(w) (w in
    the current frame), on each level from the coarsest (a search range of a few of its
    pixels) to the finest, with Huber weights (a moving hand, a changing highlight) and the
    pixels near clipping or black left out. The Jacobian is the reference image's gradient
    at the warped point times the warp's derivative in w (central differences of the
    projection, so any lens model works).

    A fit is accepted when the images overlap (`min_overlap`), agree once aligned
    (normalized cross-correlation `min_correlation`) and constrain every angle: the
    largest standard deviation of w, sqrt of the largest eigenvalue of
    sigma^2 (J^T W J)^-1, is below `max_sd_deg`. Otherwise the rotation is None: the frame
    is not stitched at a guess.

    Parameters
    ----------
    camera : the frames' camera at the home pose (its intrinsics; the size of its frames).
    finest_width : width in pixels of the finest level (at most the camera's).
    levels : pyramid levels, each half the size of the next.
    min_overlap, min_correlation, max_sd_deg : the acceptance thresholds above.
    vignetting_weight : the pull of c toward `vignetting`, per pixel compared (the default
        holds it there: on smooth images c and the rotation trade off, so the camera's c is
        measured apart, `vignetting_evidence`, and given).
    decode : (256,) the camera's codes -> linear values (`ResponseCurve.table`), which the
        log luminance is taken of; None: sRGB. Codes of another curve read as sRGB turn an
        exposure's factor into more than the offset b the model fits.
    """

    def __init__(self, camera: Camera, *, finest_width: int = 80, levels: int = 3,
                 min_overlap: float = 0.3, min_correlation: float = 0.6,
                 max_sd_deg: float = 0.08, vignetting_weight: float = 1e4,
                 decode: np.ndarray | None = None):
        self.camera = replace(camera, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
        self.min_overlap = float(min_overlap)
        self.min_correlation = float(min_correlation)
        self.max_sd_rad = math.radians(max_sd_deg)
        width = int(min(finest_width, camera.width))
        self.cameras: list[Camera] = []
        self.rays: list[np.ndarray] = []
        for k in range(levels):
            w = max(int(round(width / 2 ** k)), 8)
            h = max(int(round(camera.height * w / camera.width)), 6)
            cam = self.camera.with_size(w, h)
            self.cameras.insert(0, cam)
            self.rays.insert(0, cam.pixel_directions().reshape(-1, 3))
        # the angle of one finest pixel: the step of the central differences
        self._eps = self.cameras[-1].fov_x_eff / self.cameras[-1].width * 0.5
        self._falloff = []
        for cam in self.cameras:
            rows, cols = np.meshgrid(np.arange(cam.height), np.arange(cam.width), indexing="ij")
            self._falloff.append(self.falloff(cam, rows, cols).reshape(-1))
        #: the vignetting exponent c the fits start from (and are pulled toward)
        self.vignetting = 0.0
        self._vignetting_weight = float(vignetting_weight)
        self._decode = _LINEAR_LUT if decode is None else np.asarray(decode, np.float32)

    def images(self, codes_rgb: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """A frame's pyramid: per level (coarsest first) its log luminance (h, w) float32 and
        which pixels are usable (h, w) bool (no pixel under them clipped or black).

        Parameters
        ----------
        codes_rgb : (H, W, 3) uint8 codes in the camera's response (`decode`), RGB order.

        Returns
        -------
        list of (log luminance, usable) per level.
        """
        codes_rgb = np.ascontiguousarray(codes_rgb)
        grey = cv2.cvtColor(codes_rgb, cv2.COLOR_RGB2GRAY)
        lin = self._decode[grey]
        good = (cv2.inRange(codes_rgb, (0, 0, 0), (_CLIP_TRACK,) * 3) > 0) & (grey > 2)
        good = good.astype(np.float32)
        out = []
        for cam in self.cameras:
            size = (cam.width, cam.height)
            small = cv2.resize(lin, size, interpolation=cv2.INTER_AREA)
            usable = cv2.resize(good, size, interpolation=cv2.INTER_AREA) > 0.999
            out.append((np.log(np.maximum(small, 1e-3)).astype(np.float32), usable))
        return out

    def _project(self, level: int, dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                               np.ndarray]:
        rows, cols, ok = self.cameras[level].direction_to_pixel(dirs)
        return rows, cols, ok

    def align(self, ref: list, cur: list, guess: np.ndarray, *, max_iterations: int = 8
              ) -> PhotometricFit:
        """Fit ref_from_cur between two frames' `images`, starting from `guess`.

        Parameters
        ----------
        ref, cur : the two frames' `images`.
        guess : (3, 3) the predicted ref_from_cur (the motion model's).
        max_iterations : Gauss-Newton steps per level at most.

        Returns
        -------
        PhotometricFit : the rotation (None if refused) and the figures it was judged by.
        """
        s = _AlignState(np.asarray(guess, np.float64).copy(), 0.0, self.vignetting)
        eye = np.eye(3)
        turns = [rotation_exp(self._eps * eye[k]) for k in range(3)]
        for level in range(len(self.cameras)):
            stack = self._reference_stack(ref[level])
            img_c, ok_c = cur[level]
            values = img_c.reshape(-1).astype(np.float64)
            usable = ok_c.reshape(-1)
            for _ in range(max_iterations):
                s.steps += 1
                moved = self._step(level, stack, values, usable, turns, s)
                if moved is None:
                    return PhotometricFit(None, s.refused, 0.0, math.inf, s.steps, s.c)
                if moved < 1e-3 * self._eps:
                    break
        overlap, corr, sd = s.stats
        ok = overlap >= self.min_overlap and corr >= self.min_correlation and \
            sd <= self.max_sd_rad
        return PhotometricFit(s.r if ok else None, overlap, corr, math.degrees(sd), s.steps, s.c)

    @staticmethod
    def _reference_stack(level_image: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        """A reference level's log luminance, its central-difference gradients in x and y,
        and its usable mask, stacked (h, w, 4) for one remap."""
        img_r, ok_r = level_image
        gx = np.zeros_like(img_r)
        gy = np.zeros_like(img_r)
        gx[:, 1:-1] = (img_r[:, 2:] - img_r[:, :-2]) * 0.5
        gy[1:-1] = (img_r[2:] - img_r[:-2]) * 0.5
        return np.dstack([img_r, gx, gy, ok_r.astype(np.float32)])

    def _warp(self, level: int, stack: np.ndarray, r: np.ndarray, usable: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The reference `stack` sampled where r puts the current level's pixels: rows,
        cols, the pixels compared (usable, inside, off the border) and the samples (n, 4)."""
        cam = self.cameras[level]
        rows, cols, inside = self._project(level, self.rays[level] @ r.T)
        sample = cv2.remap(stack, cols.astype(np.float32).reshape(-1, 1),
                           rows.astype(np.float32).reshape(-1, 1), cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_CONSTANT, borderValue=0).reshape(-1, 4)
        use = usable & inside & (sample[:, 3] > 0.999) & \
            (cols > 0.5) & (cols < cam.width - 1.5) & (rows > 0.5) & \
            (rows < cam.height - 1.5)
        return rows, cols, use, sample

    def _step(self, level: int, stack: np.ndarray, values: np.ndarray, usable: np.ndarray,
              turns: list, s: _AlignState) -> float | None:
        """One Gauss-Newton step on a level, updating `s`: the size of the rotation's step,
        or None when refused (too few pixels compared, singular equations; `s.refused` the
        overlap)."""
        rows, cols, use, sample = self._warp(level, stack, s.r, usable)
        n = int(np.count_nonzero(use))
        if n < 20:
            s.refused = n / values.size
            return None
        f_w, res, huber, normal, rhs = self._normal_equations(level, rows[use], cols[use], use,
                                                              sample[use], values[use], turns, s)
        try:
            delta = -np.linalg.solve(normal + 1e-9 * np.eye(5), rhs)
        except np.linalg.LinAlgError:
            s.refused = n / values.size
            return None
        s.r = s.r @ rotation_exp(delta[:3])
        s.b += float(delta[3])
        s.c += float(delta[4])
        corr, sd = self._agreement(sample[use, 0] + s.c * f_w,
                                   values[use] + s.c * self._falloff[level][use],
                                   huber, res, normal, n)
        s.stats = (n / values.size, corr, sd)
        return float(np.linalg.norm(delta[:3]))

    def _normal_equations(self, level: int, rows: np.ndarray, cols: np.ndarray,
                          use: np.ndarray, sample: np.ndarray, values: np.ndarray, turns: list,
                          s: _AlignState) -> tuple:
        """The Huber-weighted normal equations in (w, b, c) over the pixels compared (rows,
        cols, samples and current values already restricted to them): f at the warped
        points, the residuals, the Huber weights, J^T W J (with the vignetting's prior) and
        J^T W r."""
        n = int(np.count_nonzero(use))
        f_cur = self._falloff[level][use]
        f_w, fc_w, fr_w = self._falloff_at(self.cameras[level], rows, cols)
        jac = np.empty((n, 5))
        gxu = sample[:, 1] + s.c * fc_w
        gyu = sample[:, 2] + s.c * fr_w
        rays = self.rays[level][use]
        for k in range(3):
            rk, ck, _ = self._project(level, rays @ (s.r @ turns[k]).T)
            jac[:, k] = (gxu * (ck - cols) + gyu * (rk - rows)) / self._eps
        jac[:, 3] = -1.0
        jac[:, 4] = f_w - f_cur
        res = sample[:, 0] + s.c * jac[:, 4] - values - s.b
        scale = 1.4826 * float(np.median(np.abs(res - np.median(res)))) + 1e-3
        huber = np.minimum(1.0, 1.5 * scale / np.maximum(np.abs(res), 1e-12))
        jw = jac * huber[:, None]
        normal = jw.T @ jac
        rhs = jw.T @ res
        # the falloff is the camera's: a weak pull toward its running estimate keeps
        # it where a small overlap leaves it free
        prior = self._vignetting_weight * n
        normal[4, 4] += prior
        rhs[4] += prior * (s.c - self.vignetting)
        return f_w, res, huber, normal, rhs

    @staticmethod
    def _agreement(warped: np.ndarray, seen: np.ndarray, huber: np.ndarray, res: np.ndarray,
                   normal: np.ndarray, n: int) -> tuple[float, float]:
        """The aligned images' normalized cross-correlation, and the largest standard
        deviation of the fitted angles (radians)."""
        a_ = warped - warped.mean()
        c_ = seen - seen.mean()
        corr = float((a_ * c_).sum() / math.sqrt(max((a_ * a_).sum() * (c_ * c_).sum(),
                                                     1e-24)))
        sigma2 = float((huber * res * res).sum() / max(n - 5, 1))
        try:
            cov = sigma2 * np.linalg.inv(normal)[:3, :3]
            sd = math.sqrt(max(float(np.linalg.eigvalsh(cov).max()), 0.0))
        except np.linalg.LinAlgError:
            sd = math.inf
        return corr, sd

    def vignetting_evidence(self, ref: list, cur: list, ref_from_cur: np.ndarray
                            ) -> tuple[float, float]:
        """What a pair of frames at a known relative rotation says of the vignetting c, on the
        finest level: with d = I_ref(pi(R d)) - I_cur(d) = b - c (f(pi(R d)) - f(d)), the
        least-squares c after removing the mean (b) is -sum(d' df') / sum(df'^2).

        Parameters
        ----------
        ref, cur : the two frames' `images`.
        ref_from_cur : (3, 3) their relative rotation (measured by other means: tracked
            features, which the high-pass of the tracking frames makes blind to vignetting).

        Returns
        -------
        (numerator, denominator) : sums to add over pairs; c = sum of numerators / sum of
        denominators.
        """
        level = len(self.cameras) - 1
        cam = self.cameras[level]
        img_r, ok_r = ref[level]
        img_c, ok_c = cur[level]
        rows, cols, inside = self._project(level, self.rays[level] @ np.asarray(ref_from_cur).T)
        stack = np.dstack([img_r, ok_r.astype(np.float32)])
        sample = cv2.remap(stack, cols.astype(np.float32).reshape(-1, 1),
                           rows.astype(np.float32).reshape(-1, 1), cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_CONSTANT, borderValue=0).reshape(-1, 2)
        use = ok_c.reshape(-1) & inside & (sample[:, 1] > 0.999)
        if np.count_nonzero(use) < 50:
            return 0.0, 0.0
        d = sample[use, 0] - img_c.reshape(-1)[use]
        df = self._falloff_at(cam, rows[use], cols[use])[0] - self._falloff[level][use]
        keep = np.abs(d - np.median(d)) < 3 * 1.4826 * np.median(np.abs(d - np.median(d))) \
            + 1e-3  # a moving highlight, a parallax edge
        d, df = d[keep] - d[keep].mean(), df[keep] - df[keep].mean()
        return float(-(d * df).sum()), float((df * df).sum())

    def falloff(self, camera: Camera, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """`vignetting_falloff` (kept here for the fit's callers).

        Parameters
        ----------
        camera : a level's camera (or the full frame's).
        rows, cols : (...) pixel coordinates.

        Returns
        -------
        (...) float64 f.
        """
        return vignetting_falloff(camera, rows, cols)

    @staticmethod
    def _falloff_at(camera: Camera, rows, cols):
        """f and its derivatives in the column and the row."""
        sx, sy = camera.image_scales
        ax, ay = 2 * sx / camera.width, 2 * sy / camera.height
        x = (np.asarray(cols, np.float64) + 0.5) * ax - sx
        y = (np.asarray(rows, np.float64) + 0.5) * ay - sy
        q = 1.0 + x * x + y * y
        return np.log(q), 2 * x * ax / q, 2 * y * ay / q


# ----------------------------------------------------------------------------------------------
# the tracker

#: grey code -> linear value
_LINEAR_LUT = SRGB_DECODE_LUT.astype(np.float32)
#: grey code -> log linear value (floored at 1e-3, below which codes are noise)
_LOG_LUT = np.log(np.maximum(SRGB_DECODE_LUT, 1e-3)).astype(np.float32)
#: codes above this in any channel are near clipping; corners there are not tracked
_CLIP_TRACK = 240
#: log units -> tracking-image codes (0.5 in log = 60 codes)
_HIGH_PASS_GAIN = 120.0
#: pyramidal Lucas-Kanade: 15 x 15 windows on 4 levels (motions up to about 60 pixels)
_LK = dict(winSize=(15, 15), maxLevel=3, minEigThreshold=1.5e-4,
           criteria=(cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 30, 0.01))
#: the least corner strength (OpenCV's normalized minimum eigenvalue) worth tracking: the
#: noise of a blank ceiling in the tracking frame reaches 1e-4, real corners 2e-4 to 0.1
_MIN_CORNER_EIGEN = 1.3e-4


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
        has three levels, each half the next).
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
    vignetting: float | None = None
    seed: int = 0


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


@dataclass
class _Edge:
    a: int
    b: int
    a_from_b: np.ndarray
    weight: float
    kind: str = "track"


class RotationTracker:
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
        self._velocity = np.eye(3)  # prev_from_frame of the last step: the motion predicted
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
        self._photo: list | None = None        # this frame's pyramid
        self._prev_photo: list | None = None   # the previous frame's
        self._good: tuple[list, FrameRegistration] | None = None  # the last registered frame
        self._last_photo_loop = -10**9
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
            r, n = self._guided(old, kf)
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

    # -- frames ----------------------------------------------------------------------------

    def add(self, codes_rgb: np.ndarray | None = None, *, grey: np.ndarray | None = None
            ) -> FrameRegistration:
        """Register the next frame (8-bit RGB codes, or its tracking grey frame).

        Parameters
        ----------
        codes_rgb : (H, W, 3) uint8 sRGB codes, RGB order (ignored when `grey` is given).
        grey : the frame's `grey` tracking frame, when already made.

        Returns
        -------
        FrameRegistration : the first frame is the home pose (identity rotation).
        """
        index = len(self.frames)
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
        kf = self.keyframes[-1]
        kf_i = len(self.keyframes) - 1
        if self._tracks is None or len(self._tracks) < o.min_inliers or \
                self.camera.width < o.photo_primary_width:
            return self._direct(index, g, 0)
        p0 = self._tracks.reshape(-1, 1, 2)
        # constant angular velocity: the keyframe's rays where the predicted rotation puts them
        prev_rot = self._last_rotation
        predicted = prev_rot @ self._velocity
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
            return self._direct(index, g, len(pts))
        r, inl = ransac_rotation(self._rays(pts), kf.rays[ids], self.threshold_rad, self.rng)
        n = int(np.count_nonzero(inl))
        if r is None or n < o.min_inliers or n < o.min_inlier_fraction * len(pts) or \
                not self._spread(pts[inl]):
            return self._direct(index, g, n)
        self._tracks, self._track_ids = pts[inl], ids[inl]
        self._prev_grey = g
        rotation = kf.rotation @ r
        self._velocity = prev_rot.T @ rotation
        self._measure_vignetting()
        self._last_rotation = rotation
        status = "tracked"
        if n < min(o.keyframe_tracks, 0.6 * len(kf.points)):
            new = self._make_keyframe(index, g, rotation)
            self.edges.append(_Edge(kf_i, len(self.keyframes) - 1, r, float(n)))
            self._close_loops(new)
            return self._keep(FrameRegistration(index, new.rotation.copy(),
                                                len(self.keyframes) - 1, np.eye(3), n, "keyframe"))
        return self._keep(FrameRegistration(index, rotation, kf_i, r, n, status))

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

    def _measure_vignetting(self) -> None:
        """Add the evidence of this frame and the previous one (their turn measured by the
        tracked features) to the running estimate of the vignetting, unless it was given."""
        if self.options.vignetting is not None or self._photo is None or \
                self._prev_photo is None:
            return
        num, den = self.photo.vignetting_evidence(self._prev_photo, self._photo,
                                                  self._velocity)
        sums = self._vignetting_sums
        sums[0] += num
        sums[1] += den
        # a few frames' worth of overlap before it is used
        if sums[1] > 3.0 * len(self.photo.rays[-1]) * 1e-3:
            self.photo.vignetting = float(np.clip(sums[0] / sums[1], 0.0, 3.0))

    def _direct(self, index: int, g: np.ndarray, n: int) -> FrameRegistration:
        """Fallback when too few corners track (a sky, a blank wall, blur, noise): align the
        previous frame's log-luminance pyramid to this one's (`PhotometricAligner`),
        starting from the constant angular velocity the last frames had. A fit the images do
        not support is refused and the frame skipped. The frame then becomes a keyframe."""
        prev = self._prev_result
        if prev is None or prev.rotation is None or prev.keyframe is None or \
                self._prev_photo is None or self._photo is None:
            return self._fail(index, g, n)
        fit = self.photo.align(self._prev_photo, self._photo, self._velocity)
        if fit.rotation is None:
            return self._fail(index, g, n)
        off = math.degrees(angle_between_rad(fit.rotation, self._velocity))
        if off > self._max_turn_deg():
            # a fast sweep changes its turn by more where its nods begin: a fit up to three
            # quarters of the turn per frame away is taken when the images agree closely
            speed = math.degrees(float(np.linalg.norm(rotation_log(self._velocity))))
            if self._steady < 2 or off > 0.75 * speed or fit.correlation < 0.95:
                return self._fail(index, g, n)
        return self._photometric(index, g, prev, fit.rotation, "direct")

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

    def _lost_frame(self, index: int, g: np.ndarray) -> FrameRegistration:
        """Relocalize: first align the frame photometrically to the last registered one (the
        motion model carrying the turn over the frames skipped since), then ORB-match it
        against keyframes near the last pose, then all."""
        res = self._recover(index, g)
        if res is not None:
            return res
        kps, desc = self.orb.detectAndCompute(g, None)
        if desc is None or len(kps) < self.options.loop_min_inliers:
            return self._fail(index, g, 0)
        rays = self._rays(np.array([k.pt for k in kps], np.float32))
        elapsed = max(index - self._last_index, 1)
        drift = rotation_exp(rotation_log(self._velocity) * min(elapsed, 30))
        for j in self._relocalize_order(drift):
            res = self._relocalize(index, g, j, desc, rays, elapsed)
            if res is not None:
                return res
        return self._float(index, g, drift)

    def _recover(self, index: int, g: np.ndarray) -> FrameRegistration | None:
        """`_lost_frame`'s first try: the photometric fit to the last registered frame from
        the turn the motion model predicts over the gap, when the gap is short and the
        motion was known (None when not tried or refused)."""
        if self._good is None or self._photo is None:
            return None
        photo, good = self._good
        steps = index - good.index
        # only when the motion was known: from a guess of no motion a gap's turn is a
        # search, and a wrong minimum looks as good as the right one
        if steps > self.options.photo_gap or good.keyframe is None or self._steady < 2:
            return None
        guess = rotation_exp(rotation_log(self._velocity) * steps)
        fit = self.photo.align(photo, self._photo, guess)
        # a gap's turn is predicted less well, and a wrong fit is likelier: a wider
        # gate but a stricter agreement
        if fit.rotation is not None and fit.correlation >= 0.8 and \
                angle_between_rad(fit.rotation, guess) <= \
                math.radians(self._max_turn_deg() * (1 + 0.5 * (steps - 1))):
            return self._photometric(index, g, good, fit.rotation, "recovered", steps)
        return None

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
        the pose the last motion predicts, tracked as usual and joined to the rest when a
        later keyframe matches one of it (`_link_segments`); never used before that. A frame
        with too few corners, or corners bunched, is skipped instead."""
        guess = self._last_rotation @ drift
        self._segment, self._next_segment = self._next_segment, self._next_segment + 1
        new = self._make_keyframe(index, g, guess)
        if len(new.points) < self.options.segment_corners or not self._spread(new.points):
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
