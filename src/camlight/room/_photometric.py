"""Photometric (direct) alignment for the room capture's registration
(camlight.room.registration): a rotation-only fit of two frames of one camera on a small
pyramid of log-luminance images, with the exposure offset and the lens's vignetting fitted
alongside (`PhotometricAligner`), and the vignetting falloff it models (`vignetting_falloff`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np

from ..camera import Camera
from ..colour import SRGB_DECODE_LUT
from ._rotations import angle_between_rad, rotation_exp

__all__ = ["PhotometricAligner", "PhotometricFit", "vignetting_falloff"]

#: grey code -> linear value
_LINEAR_LUT = SRGB_DECODE_LUT.astype(np.float32)
#: codes above this in any channel are near clipping; corners there are not tracked
_CLIP_TRACK = 240
#: the low-pass of a frame that is itself the finest level (`PhotometricAligner.images`)
_ANTIALIAS_SIGMA_PX = 0.7
#: the fewest pixels of a pyramid level below the finest: the default camera's coarsest
#: (20 x 15); a 70 x 40 camera's third level (18 x 10, a third of it usable under a studio's
#: lights) left too few to compare, and is left out
_MIN_LEVEL_PIXELS = 300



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
    overlap : the pixels compared (usable in both: not clipped or black, inside the
        reference) as a fraction of the usable pixels of the frame that has fewer: a frame
        mostly clipped (a low sun, a bright sky) is judged by the part that can be compared.
    correlation : the normalized cross-correlation of the aligned images over the overlap.
    sd_deg : the largest standard deviation of the fitted angles (degrees), from the
        residuals' variance and the fit's normal equations: how well the images constrain
        the rotation (a blank wall or a sky of one gradient leaves an angle free).
    iterations : Gauss-Newton steps taken, all levels together.
    vignetting : the fitted vignetting exponent c (`PhotometricAligner.falloff`).
    residual : the rms of the aligned log images' difference on the finest level (Huber
        weighted; inf where refused early): which of several models of the pair explains it
        best, where their correlations, taken of differently corrected images, cannot say.
    """

    rotation: np.ndarray | None
    overlap: float
    correlation: float
    sd_deg: float
    iterations: int
    vignetting: float = 0.0
    residual: float = math.inf


@dataclass
class _AlignState:
    """The running estimate of one `PhotometricAligner.align`: the rotation r, the exposure
    offset b, the vignetting c, the steps taken, the last (overlap, correlation, sd in
    radians), the overlap of a refused step, and the level's usable pixels (`PhotometricFit`'s
    overlap is a fraction of them)."""

    r: np.ndarray
    b: float
    c: float
    steps: int = 0
    stats: tuple[float, float, float, float] = (0.0, 0.0, math.inf, math.inf)
    refused: float = 0.0
    usable: int = 1  # the usable pixels of the frame that has fewer, on this level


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
    levels : pyramid levels, each half the size of the next (fewer where a level below the
        finest would have under 300 pixels, the default camera's coarsest, 20 x 15).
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
            if k and w * h < _MIN_LEVEL_PIXELS:
                break  # a tiny camera's coarser levels would hold too few pixels to compare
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

    @property
    def coarse_pixel_rad(self) -> float:
        """The angle of one pixel of the coarsest level at the image centre (radians): the
        step of `search`'s grid."""
        return self.cameras[0].fov_x_eff / self.cameras[0].width

    @property
    def fine_pixel_rad(self) -> float:
        """The angle of one pixel of the finest level at the image centre (radians)."""
        return self.cameras[-1].fov_x_eff / self.cameras[-1].width

    def images(self, codes_rgb: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """A frame's pyramid: per level (coarsest first) its log luminance (h, w) float32 and
        which pixels are usable (h, w) bool (no pixel under them clipped or black). A frame
        less than twice the finest level's width is blurred first (sigma 0.7 pixels), as
        area-averaging would have low-passed it.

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
        if codes_rgb.shape[1] < 2 * self.cameras[-1].width:
            # the finest level is (nearly) the frame itself, not an area average of a larger
            # one: low-pass it as the averaging would (sigma 0.7 pixels leaves a tenth of
            # the Nyquist frequency, exp(-pi^2 sigma^2 / 2)). A 70 x 40 frame's aliasing
            # otherwise drew fits a pixel off from where the motion model started them.
            lin = cv2.GaussianBlur(lin, (0, 0), _ANTIALIAS_SIGMA_PX)
            good = cv2.GaussianBlur(good, (0, 0), _ANTIALIAS_SIGMA_PX)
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
            s.usable = max(min(int(np.count_nonzero(usable)),
                               int(np.count_nonzero(ref[level][1]))), 1)
            for _ in range(max_iterations):
                s.steps += 1
                moved = self._step(level, stack, values, usable, turns, s)
                if moved is None:
                    return PhotometricFit(None, s.refused, 0.0, math.inf, s.steps, s.c)
                if moved < 1e-3 * self._eps:
                    break
        overlap, corr, sd, sigma = s.stats
        ok = overlap >= self.min_overlap and corr >= self.min_correlation and \
            sd <= self.max_sd_rad
        return PhotometricFit(s.r if ok else None, overlap, corr, math.degrees(sd), s.steps, s.c,
                              sigma)

    def search(self, ref: list, cur: list, centre: np.ndarray, radius_rad: float, *,
               keep: int = 3) -> list[np.ndarray]:
        """Starting rotations for `align` where the motion is not known: a grid of yaw and
        pitch steps about `centre`, one coarsest-level pixel apart (the distance from which
        the coarsest level's Gauss-Newton converges), out to `radius_rad` each way, scored on
        the coarsest level by the normalized cross-correlation of the two images where they
        overlap (at least `min_overlap`); the best `keep`, each more than 1.5 steps from the
        others (distinct basins, not one basin's neighbours).

        Parameters
        ----------
        ref, cur : the two frames' `images`.
        centre : (3, 3) the grid's centre, ref_from_cur (no motion, or a prediction).
        radius_rad : how far the grid reaches about the centre, radians, each of yaw and pitch.
        keep : how many hypotheses to return.

        Returns
        -------
        list of (3, 3) float64 ref_from_cur, best first (fewer where few overlap enough).
        """
        step = self.coarse_pixel_rad
        k = int(math.ceil(max(radius_rad, 0.0) / step))
        a = np.arange(-k, k + 1) * step
        pitch, yaw = (g.ravel() for g in np.meshgrid(a, a, indexing="ij"))
        hyps = np.stack([np.asarray(centre, np.float64) @ rotation_exp([x, y, 0.0])
                         for x, y in zip(pitch, yaw)])
        score, _ = self._coarse_scores(ref[0], cur[0], hyps)
        picked: list[int] = []
        for i in np.argsort(-score):
            if not np.isfinite(score[i]) or len(picked) >= keep:
                break
            if all(math.hypot(pitch[i] - pitch[j], yaw[i] - yaw[j]) > 1.5 * step
                   for j in picked):
                picked.append(int(i))
        return [hyps[i] for i in picked]

    def comparable(self, ref: list, cur: list, ref_from_cur: np.ndarray) -> int:
        """How many coarsest-level pixels two frames' `images` would compare at a rotation
        (usable in both, inside the reference): which stored frame a lost one is best
        aligned to.

        Parameters
        ----------
        ref, cur : the two frames' `images`.
        ref_from_cur : (3, 3) the rotation.

        Returns
        -------
        int : the pixel count.
        """
        return int(self._coarse_scores(ref[0], cur[0], np.asarray(ref_from_cur)[None])[1][0])

    def _coarse_scores(self, ref0: tuple, cur0: tuple, hyps: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
        """The coarsest level's normalized cross-correlation (n,) of the reference warped by
        each of the rotations `hyps` (n, 3, 3) and the current frame (-inf where they overlap
        by less than `min_overlap` of the usable pixels of the frame with fewer, or 20
        pixels), and the pixels compared (n,)."""
        cam = self.cameras[0]
        img_r, ok_r = ref0
        img_c, ok_c = cur0
        dirs = np.einsum("hij,nj->hni", hyps, self.rays[0])
        rows, cols, inside = cam.direction_to_pixel(dirs)
        stack = np.dstack([img_r, ok_r.astype(np.float32)])
        sample = cv2.remap(stack, cols.astype(np.float32), rows.astype(np.float32),
                           cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        m = (inside & ok_c.reshape(1, -1) & (sample[..., 1] > 0.999)).astype(np.float64)
        count = m.sum(axis=1)
        a_ = sample[..., 0].astype(np.float64)
        c_ = np.broadcast_to(img_c.reshape(1, -1).astype(np.float64), a_.shape)
        safe = np.maximum(count, 1.0)
        am = (m * a_).sum(axis=1) / safe
        cm = (m * c_).sum(axis=1) / safe
        da, dc = (a_ - am[:, None]) * m, (c_ - cm[:, None]) * m
        corr = (da * dc).sum(axis=1) / np.sqrt(np.maximum((da * da).sum(axis=1) *
                                                          (dc * dc).sum(axis=1), 1e-24))
        least = max(self.min_overlap * min(np.count_nonzero(ok_c), np.count_nonzero(ok_r)), 20)
        return np.where(count >= least, corr, -np.inf), count

    def align_search(self, ref: list, cur: list, centre: np.ndarray, radius_rad: float, *,
                     also: tuple = ()) -> PhotometricFit:
        """`align` from each of `search`'s hypotheses (and the rotations `also`, e.g. the
        motion model's prediction), keeping the best-agreeing accepted fit only when it is
        really better than every other accepted fit that lies elsewhere.

        Two fits lie elsewhere when more than one finest pixel apart (fits that converged to
        one minimum agree within a fraction of one). The best (highest correlation rho) is
        kept when every fit elsewhere leaves at least twice its unexplained variance,
        1 - rho^2 (a wrong minimum of a scene with structure misaligns it; a scene whose
        minima agree about equally well, a blank wall, a periodic facade, does not fix the
        turn): otherwise the fit is refused.

        Parameters
        ----------
        ref, cur : the two frames' `images`.
        centre, radius_rad : `search`'s grid.
        also : further (3, 3) starting rotations.

        Returns
        -------
        PhotometricFit : as `align`'s (rotation None when refused or ambiguous).
        """
        starts = self.search(ref, cur, centre, radius_rad) + [np.asarray(g) for g in also]
        fits = [self.align(ref, cur, g) for g in starts]
        good = sorted((f for f in fits if f.rotation is not None), key=lambda f: -f.correlation)
        if not good:
            return fits[0] if fits else PhotometricFit(None, 0.0, 0.0, math.inf, 0)
        best = good[0]
        pixel = self.fine_pixel_rad
        unexplained = 1.0 - best.correlation ** 2
        for other in good[1:]:
            if angle_between_rad(best.rotation, other.rotation) > pixel and \
                    1.0 - other.correlation ** 2 < 2.0 * unexplained:
                return replace(best, rotation=None)
        return best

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
            s.refused = n / s.usable
            return None
        f_w, res, huber, normal, rhs = self._normal_equations(level, rows[use], cols[use], use,
                                                              sample[use], values[use], turns, s)
        try:
            delta = -np.linalg.solve(normal + 1e-9 * np.eye(5), rhs)
        except np.linalg.LinAlgError:
            s.refused = n / s.usable
            return None
        s.r = s.r @ rotation_exp(delta[:3])
        s.b += float(delta[3])
        s.c += float(delta[4])
        corr, sd, sigma = self._agreement(sample[use, 0] + s.c * f_w,
                                          values[use] + s.c * self._falloff[level][use],
                                          huber, res, normal, n)
        s.stats = (n / s.usable, corr, sd, sigma)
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
                   normal: np.ndarray, n: int) -> tuple[float, float, float]:
        """The aligned images' normalized cross-correlation, the largest standard
        deviation of the fitted angles (radians) and the residuals' Huber-weighted rms."""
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
        return corr, sd, math.sqrt(sigma2)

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
