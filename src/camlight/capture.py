"""Frames in: still images, and a webcam simulated from a panorama (docs/evaluation.md, "Protocol",
step 2). Live sources (cameras, video files, image sequences) build on these.

`WebcamSimulator` is the one simulated webcam: the evaluation protocol's supersampled stills
(`simulate_webcam`) and the live `sim:PANORAMA` source (`sources.SimulatedSource`, its `fast`
lookup) are both its frames.

`CameraEffects` are a real webcam's defects (docs/room-capture.md, "A real webcam's defects"):
lens distortion in OpenCV's model, vignetting, JPEG (MJPEG) compression and a lagging
grey-world auto white balance for any frame, and for a moving camera (the sweep,
camlight.room.sweep) motion blur over the exposure time and a rolling shutter. Each is
simulated from its own definition, independent of the capture's code, so that tests can hold
the capture against it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from .camera import Camera
from .colour import SRGB_ENCODE_LUT_16, luminance
from .envmap import EnvMap, rotation_y
from .errors import UsageError
from .io import decode_8bit
from .response import WEBCAM_RESPONSE, ResponseCurve
from .white_balance import GreyWorldBalance

__all__ = ["CAMERA_EFFECTS", "CameraEffects", "GreyWorldBalance", "REALISTIC_EFFECTS",
           "SimulatedFrame", "WebcamSimulator", "default_webcam", "simulate_webcam"]

#: the defects ``--camera-effects`` names: name -> (CameraEffects field, its realistic value)
CAMERA_EFFECTS: dict[str, tuple[str, object]] = {
    "blur": ("exposure_s", 1.0 / 60.0),
    "rolling-shutter": ("readout_s", 1.0 / 40.0),
    "vignetting": ("vignetting", 0.30),
    "distortion": ("distortion", (-0.06, 0.0, 0.0, 0.0, 0.0)),
    "jpeg": ("jpeg_quality", 80),
    "awb": ("awb_rate", 0.15),
    "response": ("response", WEBCAM_RESPONSE),
}
#: the effects of ``--camera-effects realistic`` (a 1/60 s exposure, 30% corner vignetting,
#: k1 = -0.06, JPEG quality 80, a grey-world white balance lagging at 0.15 a frame)
REALISTIC_EFFECTS = ("blur", "vignetting", "distortion", "jpeg", "awb")


@dataclass(frozen=True)
class CameraEffects:
    """A real webcam's defects, each off at its default (docs/room-capture.md).

    Attributes
    ----------
    exposure_s : motion blur: the shutter is open this long (seconds), centred on the frame's
        time; a moving camera (the sweep) integrates sub-frames rendered at the rotations it
        passes through, about one every half pixel of motion. 0: an instant exposure.
    readout_s : rolling shutter: row r is exposed (r / (H - 1) - 1/2) readout_s after the
        frame's time (the middle row at it). 0: a global shutter.
    vignetting : the fraction of light lost at the image corners, in [0, 1): a cos^n falloff,
        V = (1 + x^2 + y^2)^(-n/2) in the lens's normalized image coordinates (x, y) (for a
        pinhole, cos^n of the angle off the axis), with n chosen so that the corner pixels'
        V is 1 - vignetting. Applied to the radiance before the auto exposure meters it.
    distortion : OpenCV's (k1, k2, p1, p2, k3) in normalized coordinates (x, y) = ((u - cx) /
        fx, (v - cy) / fy), fx = W / (2 tan(fov_x / 2)), cx = (W - 1) / 2 (pixel centres at
        whole numbers): a world ray at undistorted (x, y) is imaged at x (1 + k1 r^2 + k2 r^4
        + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2), and likewise for y (OpenCV's
        `projectPoints`). Pinhole cameras only. The capture is not told.
    jpeg_quality : 0: frames delivered lossless; 1-100: each 8-bit frame goes through
        OpenCV's JPEG encoder at this quality and back (an MJPEG webcam).
    awb_rate : 0: a fixed white balance; otherwise a grey-world auto white balance lagging at
        this rate per frame (`GreyWorldBalance`), in (0, 1] (1: no lag). A bracketed sweep
        (camlight.room.sweep.simulate_sweep) holds the balance its first frame settled on,
        as `camlight capture --bracket` turns a camera's automatic balance off.
    response : the camera's response curve (camlight.response.ResponseCurve), the one its
        linear values are encoded by before the noise and quantization: sRGB by default;
        ``--camera-effects response`` takes `camlight.response.WEBCAM_RESPONSE`, a 1.9 power
        law with a rolled-off shoulder (code 128 is 0.11 of white, sRGB's 0.22). Not in
        ``realistic`` (whose targets were set with sRGB frames). The capture is not told.

    Sensor noise is the simulators' own ``noise_std`` (`WebcamSimulator`, SweepPath).

    Raises
    ------
    UsageError
        On construction, for a negative time, a vignetting outside [0, 1), a distortion that is
        not five finite numbers, a quality outside 0-100 or a rate outside [0, 1].
    """

    exposure_s: float = 0.0
    readout_s: float = 0.0
    vignetting: float = 0.0
    distortion: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)
    jpeg_quality: int = 0
    awb_rate: float = 0.0
    response: ResponseCurve = ResponseCurve()

    def __post_init__(self) -> None:
        for name in ("exposure_s", "readout_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise UsageError(f"expected a time >= 0 s, got {v}", param=name)
        if not (math.isfinite(self.vignetting) and 0 <= self.vignetting < 1):
            raise UsageError(f"expected a corner loss in [0, 1), got {self.vignetting}",
                             param="vignetting")
        d = tuple(float(v) for v in self.distortion)
        if len(d) != 5 or not all(math.isfinite(v) for v in d):
            raise UsageError(f"expected OpenCV's five (k1, k2, p1, p2, k3), got "
                             f"{self.distortion}", param="distortion")
        object.__setattr__(self, "distortion", d)
        if int(self.jpeg_quality) != self.jpeg_quality or not 0 <= self.jpeg_quality <= 100:
            raise UsageError(f"expected a JPEG quality 1-100 (0: none), got "
                             f"{self.jpeg_quality}", param="jpeg_quality")
        if not (math.isfinite(self.awb_rate) and 0 <= self.awb_rate <= 1):
            raise UsageError(f"expected a rate in [0, 1], got {self.awb_rate}",
                             param="awb_rate")
        if not isinstance(self.response, ResponseCurve):
            raise UsageError(f"expected a camlight.response.ResponseCurve, got "
                             f"{self.response!r}", param="response")

    @classmethod
    def parse(cls, text: str) -> "CameraEffects":
        """``--camera-effects``: "none", "realistic" (`REALISTIC_EFFECTS`) or names of
        `CAMERA_EFFECTS` separated by commas, each at its realistic value.

        Parameters
        ----------
        text : the names.

        Returns
        -------
        CameraEffects

        Raises
        ------
        UsageError
            For a name not in `CAMERA_EFFECTS` (the message lists them).

        Examples
        --------
        >>> CameraEffects.parse("jpeg,vignetting")
        CameraEffects(exposure_s=0.0, readout_s=0.0, vignetting=0.3, distortion=(0.0, 0.0, 0.0, 0.0, 0.0), jpeg_quality=80, awb_rate=0.0, response=ResponseCurve(kind='srgb', params=()))
        >>> CameraEffects.parse("none") == CameraEffects()
        True
        """
        names = [n.strip().lower() for n in str(text).split(",") if n.strip()]
        if names == ["none"]:
            return cls()
        if names == ["realistic"]:
            names = list(REALISTIC_EFFECTS)
        values = {}
        for n in names:
            if n not in CAMERA_EFFECTS:
                raise UsageError(f"unknown camera effect {n!r}; expected none, realistic or "
                                 f"some of: {', '.join(CAMERA_EFFECTS)}",
                                 param="camera_effects")
            field, value = CAMERA_EFFECTS[n]
            values[field] = value
        return cls(**values)

    @property
    def names(self) -> tuple[str, ...]:
        """The `CAMERA_EFFECTS` names of the effects that are on."""
        return tuple(n for n, (f, _) in CAMERA_EFFECTS.items()
                     if getattr(self, f) != getattr(CameraEffects, f))

    # -- the lens ------------------------------------------------------------------------------

    def _normalized(self, camera: Camera, rows, cols) -> tuple[np.ndarray, np.ndarray]:
        """OpenCV's normalized image coordinates (x right, y down) of pixels."""
        sx, sy = camera.image_scales
        x = (2.0 * (np.asarray(cols, np.float64) + 0.5) / camera.width - 1.0) * sx
        y = (2.0 * (np.asarray(rows, np.float64) + 0.5) / camera.height - 1.0) * sy
        return x, y

    def distort(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """OpenCV's distortion of normalized image coordinates (the class docstring's formula).

        Parameters
        ----------
        x, y : (...) undistorted normalized coordinates (x right, y down).

        Returns
        -------
        xd, yd : (...) float64 distorted coordinates.
        """
        k1, k2, p1, p2, k3 = self.distortion
        x = np.asarray(x, np.float64)
        y = np.asarray(y, np.float64)
        r2 = x * x + y * y
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        return (x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)

    def undistort(self, xd: np.ndarray, yd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """`distort`'s inverse by Newton's method (to 1e-12; the model is smooth and close to
        the identity over a webcam's image).

        Parameters
        ----------
        xd, yd : (...) distorted normalized coordinates.

        Returns
        -------
        x, y : (...) float64 undistorted coordinates.
        """
        xd = np.asarray(xd, np.float64)
        yd = np.asarray(yd, np.float64)
        x, y = xd.copy(), yd.copy()
        h = 1e-7
        for _ in range(30):
            fx, fy = self.distort(x, y)
            ex, ey = fx - xd, fy - yd
            if max(float(np.abs(ex).max(initial=0)), float(np.abs(ey).max(initial=0))) < 1e-12:
                break
            ax, ay = self.distort(x + h, y)
            bx, by = self.distort(x, y + h)
            j11, j21 = (ax - fx) / h, (ay - fy) / h
            j12, j22 = (bx - fx) / h, (by - fy) / h
            det = j11 * j22 - j12 * j21
            x = x - (j22 * ex - j12 * ey) / det
            y = y - (-j21 * ex + j11 * ey) / det
        return x, y

    def pixel_rays(self, camera: Camera, rows=None, cols=None) -> np.ndarray:
        """The world directions the pixels of `camera` (at its own orientation) see through
        the distorted lens: each pixel's undistorted position, through `camera`'s own model.

        Parameters
        ----------
        camera : the webcam (a pinhole when there is distortion).
        rows, cols : (...) pixel coordinates (default: every pixel centre, (H, W)).

        Returns
        -------
        (..., 3) float64 unit directions, world frame (`Camera.pixel_to_direction` where there
        is no distortion).

        Raises
        ------
        UsageError
            For distortion on a camera that is not a pinhole.
        """
        if rows is None:
            rows, cols = np.meshgrid(np.arange(camera.height), np.arange(camera.width),
                                     indexing="ij")
        if not any(self.distortion):
            return camera.pixel_to_direction(rows, cols)
        if camera.model != "pinhole":
            raise UsageError(f"lens distortion is simulated on a pinhole camera, got "
                             f"{camera.model}", param="distortion")
        x, y = self.undistort(*self._normalized(camera, rows, cols))
        sx, sy = camera.image_scales
        return camera.pixel_to_direction((y / sy + 1.0) * camera.height / 2 - 0.5,
                                         (x / sx + 1.0) * camera.width / 2 - 0.5)

    def vignette(self, camera: Camera) -> np.ndarray:
        """The vignetting V of every pixel (H, W) float32 (1 with no vignetting).

        Parameters
        ----------
        camera : the webcam.

        Returns
        -------
        (H, W) float32 in (0, 1]: the class docstring's cos^n falloff, 1 - vignetting at the
        corner pixels.
        """
        if self.vignetting == 0:
            return np.ones((camera.height, camera.width), np.float32)
        rows, cols = np.meshgrid(np.arange(camera.height), np.arange(camera.width),
                                 indexing="ij")
        x, y = self._normalized(camera, rows, cols)
        r2 = x * x + y * y
        n = -2.0 * math.log1p(-self.vignetting) / math.log1p(float(r2[0, 0]))
        return ((1.0 + r2) ** (-n / 2)).astype(np.float32)

    def compress(self, codes: np.ndarray) -> np.ndarray:
        """An 8-bit frame through the webcam's JPEG encoder and back (unchanged when
        jpeg_quality is 0).

        Parameters
        ----------
        codes : (H, W, 3) uint8 sRGB codes, RGB order.

        Returns
        -------
        (H, W, 3) uint8 : OpenCV's JPEG decoding of its own encoding at `jpeg_quality`
        (4:2:0 chroma, 8 x 8 blocks).
        """
        if not self.jpeg_quality:
            return codes
        ok, data = cv2.imencode(".jpg", np.ascontiguousarray(codes[..., ::-1]),
                                [cv2.IMWRITE_JPEG_QUALITY, int(self.jpeg_quality)])
        if not ok:
            raise UsageError("OpenCV could not JPEG-encode the frame", param="jpeg_quality")
        return np.ascontiguousarray(cv2.imdecode(data, cv2.IMREAD_COLOR)[..., ::-1])


def default_webcam(mirrored: bool = False) -> Camera:
    """The evaluation's webcam: 800 x 600, 62 x 48 degrees, pinhole, looking along +z.

    Parameters
    ----------
    mirrored : whether its frames are mirrored ("selfie"): the image column grows toward world
        +x instead of -x (docs/conventions.md).

    Returns
    -------
    Camera : W 800 x H 600 pixels, full apertures 62 x 48 degrees (held in radians), no
        rotation: the optical axis is world +z, toward the viewer.
    """
    return Camera.from_degrees(800, 600, 62.0, 48.0, mirrored=mirrored)


@dataclass(frozen=True, eq=False)
class SimulatedFrame:
    """A simulated webcam frame.

    Attributes
    ----------
    encoded : (H, W, 3) what the camera delivers: uint8 sRGB RGB codes (LDR) or, for the HDR
        variant, float32 linear RGB (then the same array as `linear`).
    linear : (H, W, 3) float32 linear RGB, the radiance the pipeline sees (the decoded frame
        for LDR: `io.decode_8bit` of `encoded`, so within [0, 1]; unclipped for HDR).
    exposure : k, the dimensionless scale applied to the panorama's radiance before clipping
        (it brings the mean frame luminance to the simulator's key, 0.18 by default).
    """

    encoded: np.ndarray
    linear: np.ndarray
    exposure: float


class WebcamSimulator:
    """A webcam `camera` looking at `panorama` turned about +y by any yaw.

    What depends only on the camera (the directions of its pixels' samples, or for `fast` the
    pixel -> panorama lookup) is made once; each frame is then the panorama's radiance at
    those samples, exposed and encoded as a webcam does.

    Parameters
    ----------
    panorama : the environment (any projection; lat-long for `fast`), linear radiance.
    camera : the webcam (default `default_webcam`).
    supersample : s; each pixel averages s^2 bilinear samples of the panorama, on the s x s grid
        of offsets (i + 1/2) / s - 1/2 pixels.
    key : the exposure k brings the frame's mean luminance to `key` (auto exposure).
    noise_std : Gaussian sensor noise in encoded units [0, 1], added after the sRGB encoding
        and before the 8-bit quantization.
    fast : the live path (30 frames a second): one sample per pixel of a lat-long panorama.
        Turning about +y shifts a lat-long map sideways, so the pixel -> panorama lookup is
        made once and each frame is one `cv2.remap` with the columns shifted by yaw W / 2 pi;
        the sRGB encoding is by table (`SRGB_ENCODE_LUT_16`) and the noise is drawn in
        float32. It matches the exact lookup within bilinear interpolation and the table's
        rounding (tests/test_sources.py).
    effects : the webcam's defects (`CameraEffects`; default none): its distortion, vignetting,
        JPEG compression and white balance (for one still frame, the grey world settled on
        it). Motion blur and the rolling shutter need a moving camera: the sweep's
        (camlight.room.sweep), ignored here.

    Examples
    --------
    >>> pano = EnvMap(np.full((8, 16, 3), 2.0, np.float32), "latlong")
    >>> sim = WebcamSimulator(pano, Camera.from_degrees(8, 6, 60.0, 45.0), supersample=1)
    >>> shot = sim.frame(yaw_rad=0.5)
    >>> shot.encoded.dtype.name, shot.encoded.shape, round(shot.exposure, 3)
    ('uint8', (6, 8, 3), 0.09)
    """

    def __init__(self, panorama: EnvMap, camera: Camera | None = None, *, supersample: int = 2,
                 key: float = 0.18, noise_std: float = 0.0, fast: bool = False,
                 effects: CameraEffects | None = None):
        self.panorama = panorama
        self.effects = effects = effects or CameraEffects()
        self.camera = camera = camera or default_webcam()
        self.supersample = s = int(supersample)
        self.key = float(key)
        self.noise_std = float(noise_std)
        self.fast = bool(fast)
        if s < 1:
            raise UsageError(f"expected a whole number >= 1, got {supersample}",
                             param="supersample")
        if self.fast:
            if s != 1 or panorama.projection != "latlong":
                raise UsageError("the fast lookup takes one sample per pixel of a lat-long "
                                 f"panorama, got supersample {s} of a {panorama.projection} map",
                                 param="fast")
            data = panorama.data
            h, w = data.shape[:2]
            # one wrapped column on each side so that bilinear lookups across the seam are right
            self._pano = np.ascontiguousarray(np.concatenate([data[:, -1:], data, data[:, :1]],
                                                             1))
            self._pano_w = w
            dirs = effects.pixel_rays(camera)
            # lat-long (docs/conventions.md): azimuth phi = atan2(-x, z) = 2 pi (u - 1/2),
            # elevation e = asin(y)
            phi = np.arctan2(-dirs[..., 0], dirs[..., 2])
            elev = np.arcsin(np.clip(dirs[..., 1], -1.0, 1.0))
            self._cols = ((phi / (2 * np.pi) + 0.5) * w - 0.5).astype(np.float32)
            self._rows = ((0.5 - elev / np.pi) * h - 0.5).astype(np.float32)
        else:
            offsets = (np.arange(s) + 0.5) / s - 0.5
            rows, cols = np.meshgrid(np.arange(camera.height), np.arange(camera.width),
                                     indexing="ij")
            self._dirs = [effects.pixel_rays(camera, rows + dy, cols + dx)
                          for dy in offsets for dx in offsets]
        self._vignette = effects.vignette(camera)[..., None] if effects.vignetting else None

    def radiance(self, yaw_rad: float = 0.0) -> np.ndarray:
        """The linear radiance the camera sees of the panorama turned by `yaw_rad` about +y,
        before exposure.

        Parameters
        ----------
        yaw_rad : the panorama's turn about world +y, radians (right-handed: positive turns
            +z toward +x); the camera stays put.

        Returns
        -------
        numpy.ndarray : (H, W, 3) float32 linear RGB of the camera's size, in the panorama's
            radiance units; each pixel the mean of its supersample^2 bilinear samples (one
            `cv2.remap` lookup for `fast`), times the effects' vignetting.
        """
        if self.fast:
            # the turned panorama seen along w is the panorama at R_y(yaw)^T w: azimuth + yaw
            shift = yaw_rad / (2 * np.pi) * self._pano_w
            cols = np.mod(self._cols + np.float32(shift) + 0.5, self._pano_w) + 0.5
            out = cv2.remap(self._pano, cols, self._rows, cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_REPLICATE)
            return out if self._vignette is None else out * self._vignette
        acc = np.zeros((self.camera.height, self.camera.width, 3), dtype=np.float64)
        turn = rotation_y(yaw_rad)
        for dirs in self._dirs:
            acc += self.panorama.sample(dirs @ turn)  # R^T w: the turned panorama seen along w
        n = self.supersample
        out = (acc / (n * n)).astype(np.float32)
        return out if self._vignette is None else out * self._vignette

    def exposure_for(self, radiance: np.ndarray) -> float:
        """The auto exposure: k = key / mean luminance of `radiance` (1 for a black frame).

        Parameters
        ----------
        radiance : (H, W, 3) linear RGB, the frame before exposure (`radiance`).

        Returns
        -------
        float : k, dimensionless; `radiance` * k has mean Rec. 709 luminance `key`.
        """
        mean = float(luminance(radiance).mean())
        return self.key / mean if mean > 0 else 1.0

    def codes(self, exposed: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """The 8-bit RGB codes of exposed linear radiance: clipped to [0, 1], encoded by the
        effects' response (sRGB by default), given the sensor noise (from `rng`), quantized.

        Parameters
        ----------
        exposed : (H, W, 3) linear RGB, already scaled by the exposure (1 is the sensor's
            white).
        rng : numpy Generator for the Gaussian noise of `noise_std` (encoded units, added
            before rounding), or None for a fresh unseeded one; unused when `noise_std` is 0.

        Returns
        -------
        numpy.ndarray : (H, W, 3) uint8 sRGB codes, round(255 * encoded) clipped to [0, 255]
            (for `fast` the encoding is by 16-bit table), then through the effects' JPEG.
        """
        curve = self.effects.response
        if self.fast and curve.is_srgb:
            index = np.clip(exposed, 0.0, 1.0) * np.float32(65535) + np.float32(0.5)
            encoded = SRGB_ENCODE_LUT_16[index.astype(np.uint16)]  # sRGB by table (16-bit)
            if self.noise_std > 0:
                rng = rng if rng is not None else np.random.default_rng()
                encoded += rng.standard_normal(encoded.shape, dtype=np.float32) \
                    * np.float32(self.noise_std)
        else:
            encoded = curve.encode(np.clip(exposed, 0.0, 1.0))
            if self.noise_std > 0:
                rng = rng if rng is not None else np.random.default_rng()
                encoded = encoded + rng.normal(0.0, self.noise_std, encoded.shape
                                               ).astype(np.float32)
        return self.effects.compress(np.clip(np.round(encoded * np.float32(255)), 0, 255
                                             ).astype(np.uint8))

    def frame(self, yaw_rad: float = 0.0, *, hdr: bool = False,
              rng: np.random.Generator | None = None, radiance: np.ndarray | None = None
              ) -> SimulatedFrame:
        """The frame at `yaw_rad`, auto-exposed to `key`: 8-bit (decoded as a camera's frame
        is) or, with `hdr`, linear and unclipped. `radiance` (from `radiance(yaw_rad)`) saves
        the lookup when one view is wanted both ways.

        Parameters
        ----------
        yaw_rad : the panorama's turn about world +y, radians (as in `radiance`).
        hdr : keep the frame linear and unclipped (no encoding, no noise, no quantizing).
        rng : numpy Generator for the sensor noise (see `codes`), or None.
        radiance : (H, W, 3) linear RGB, the unexposed view `radiance(yaw_rad)` if already
            made; None looks it up. Not checked against `yaw_rad`.

        Returns
        -------
        SimulatedFrame : the encoded frame (uint8 sRGB, or float32 linear with `hdr`), its
            linear RGB decoding, and the exposure k.
        """
        radiance = self.radiance(yaw_rad) if radiance is None else radiance
        k = self.exposure_for(radiance)
        exposed = radiance * np.float32(k)
        if self.effects.awb_rate > 0:
            exposed = exposed * GreyWorldBalance.target(exposed).astype(np.float32)
        if hdr:
            return SimulatedFrame(exposed, exposed, k)
        frame = self.codes(exposed, rng)
        return SimulatedFrame(frame, decode_8bit(frame), k)


def simulate_webcam(panorama: EnvMap, camera: Camera | None = None, *, yaw_rad: float = 0.0,
                    supersample: int = 2, key: float = 0.18, hdr: bool = False,
                    noise_std: float = 0.0, rng: np.random.Generator | None = None
                    ) -> SimulatedFrame:
    """What `camera` records of `panorama` turned about +y by `yaw_rad`: one
    `WebcamSimulator` frame.

    Each pixel averages `supersample`^2 bilinear samples; the exposure k brings the mean
    luminance to `key`; the LDR frame is clipped to [0, 1], sRGB-encoded and quantized to 8 bits
    (with optional Gaussian sensor noise of `noise_std`, in encoded units, before quantizing).
    With `hdr` the frame stays linear and unclipped. For several yaws of one camera, make one
    `WebcamSimulator` and call its `frame`.

    Parameters
    ----------
    panorama : the environment (any projection), linear RGB radiance.
    camera : the webcam (default `default_webcam`: 800 x 600, 62 x 48 degrees, raw).
    yaw_rad : the panorama's turn about world +y, radians (positive turns +z toward +x).
    supersample : s, a whole number >= 1; each pixel averages s^2 bilinear samples.
    key : the mean frame luminance the auto exposure aims at (linear, 0.18 by default).
    hdr : return the exposed frame linear and unclipped instead of 8-bit sRGB.
    noise_std : Gaussian sensor noise, in encoded sRGB units [0, 1], before quantizing.
    rng : numpy Generator for the noise, or None for a fresh unseeded one.

    Returns
    -------
    SimulatedFrame : `encoded` (H, W, 3) uint8 sRGB (float32 linear with `hdr`), `linear`
        (H, W, 3) float32 linear RGB, and the exposure k, for the camera's H x W.
    """
    sim = WebcamSimulator(panorama, camera, supersample=supersample, key=key,
                          noise_std=noise_std)
    return sim.frame(yaw_rad, hdr=hdr, rng=rng)
