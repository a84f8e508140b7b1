"""Camera calibration from pictures of a checkerboard, through OpenCV (docs/camera.md), and the
synthetic camera that renders such pictures for a lens of known intrinsics and distortion.

Calibration: each view's inner corners are found by ``cv2.findChessboardCornersSB`` (sub-pixel
by itself; ``cv2.findChessboardCorners`` + ``cv2.cornerSubPix`` where it fails), and
``cv2.calibrateCamera`` (model "opencv": k1, k2, p1, p2, k3) or ``cv2.fisheye.calibrate``
(model "fisheye": k1..k4) fits the intrinsics, the distortion and every view's pose to them,
minimising the reprojection error (Zhang 2000, "A flexible new technique for camera
calibration"). The result is a `camlight.camera.Camera` in OpenCV's pixel convention
(docs/camera.md gives the axes' mapping).

Board: `board` = (columns, rows) of *inner* corners (9 x 6 for a board of 10 x 7 squares), on a
plane Z = 0 in the board's frame, corner (i, j) at (i s, j s, 0) for the square size s metres.
A ChArUco board (`Charuco`: squares across and down, ArUco markers in the white squares,
``cv2.aruco.CharucoDetector``) names every corner it finds, so a view that shows only part of
the board still counts; its corners are OpenCV's (`CharucoBoard.getChessboardCorners`, the
board's outer corner at the origin).

Synthetic views (`render_board_views`): for every pixel of a supersampled grid the camera's
exact ray (`Camera.pixel_to_direction`, so its distortion's exact inverse) meets the board
plane at a known pose; ``cv2.remap`` reads a sharp texture of the board there, and the grid is
area-averaged to the frame. The true corner positions follow from the forward model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from .camera import Camera
from .colour import linear_to_srgb
from .errors import InputError, UsageError

__all__ = ["BoardPose", "Calibration", "Charuco", "MIN_VIEWS", "board_corners",
           "calibrate_camera", "default_board_poses", "find_board_corners",
           "find_charuco_corners", "parse_board", "parse_square", "render_board_views"]

#: the fewest usable views a calibration accepts: OpenCV solves with two, but three or more
#: poses are what separate the focal length from the distortion and the poses
MIN_VIEWS = 3


def parse_board(text: str) -> tuple[int, int]:
    """'9x6' -> (9, 6): columns and rows of inner corners (the ``--board`` flag's form).

    Parameters
    ----------
    text : "CxR", both whole numbers >= 2 (inner corners, one fewer than squares each way).

    Returns
    -------
    columns, rows : int each.

    Raises
    ------
    UsageError : not two whole numbers >= 2 (``param="board"``), or a square board (its
        corners' order is ambiguous under rotation).

    Examples
    --------
    >>> parse_board("9x6")
    (9, 6)
    """
    parts = text.lower().replace("*", "x").split("x")
    try:
        cols, rows = (int(p) for p in parts)
    except ValueError:
        raise UsageError(f"expected inner corners CxR such as 9x6, got {text!r}",
                         param="board") from None
    if cols < 2 or rows < 2:
        raise UsageError(f"expected at least 2x2 inner corners, got {text!r}", param="board")
    if cols == rows:
        raise UsageError(f"a square board ({text}) has no orientation: use one with more "
                         "corners one way than the other, such as 9x6", param="board")
    return cols, rows


def parse_square(text: str) -> float:
    """'25mm' -> 0.025: the side of one square in metres (the ``--square`` flag's form).

    Parameters
    ----------
    text : a positive number with a unit mm, cm, m or in (no unit: millimetres).

    Returns
    -------
    float : metres.

    Raises
    ------
    UsageError : not a positive finite length (``param="square"``).

    Examples
    --------
    >>> parse_square("25mm"), parse_square("2.5cm"), parse_square("1in")
    (0.025, 0.025, 0.0254)
    """
    units = {"mm": 1e-3, "cm": 1e-2, "in": 0.0254, "m": 1.0}
    t = text.strip().lower()
    scale = 1e-3
    for unit, factor in units.items():
        if t.endswith(unit):
            t, scale = t[: -len(unit)].strip(), factor
            break
    try:
        value = float(t)
    except ValueError:
        raise UsageError(f"expected a length such as 25mm, got {text!r}", param="square") \
            from None
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f"expected a length > 0 such as 25mm, got {text!r}", param="square")
    return round(value * scale, 12)


@dataclass(frozen=True)
class Charuco:
    """A ChArUco board: a checkerboard with ArUco markers in its white squares.

    Attributes
    ----------
    squares : (across, down) squares, each >= 2.
    square_m, marker_m : the side of a square and of a marker, metres (marker < square).
    dictionary : the ArUco dictionary's name in ``cv2.aruco`` (e.g. "DICT_4X4_50").

    Raises
    ------
    UsageError
        On construction, for too few squares, a marker not smaller than a square, an unknown
        dictionary, or one with fewer markers than the board's white squares.
    """

    squares: tuple[int, int]
    square_m: float
    marker_m: float
    dictionary: str = "DICT_4X4_50"

    def __post_init__(self) -> None:
        if min(self.squares) < 2:
            raise UsageError(f"a ChArUco board needs at least 2x2 squares, got "
                             f"{self.squares[0]}x{self.squares[1]}", param="board")
        if not 0 < self.marker_m < self.square_m:
            raise UsageError(f"expected a marker smaller than the square ({self.square_m:g} m), "
                             f"got {self.marker_m:g} m", param="marker")
        names = sorted(n for n in dir(cv2.aruco) if n.startswith("DICT_") and "APRILTAG" not in n
                       and "ARUCO_ORIGINAL" not in n and "MIP" not in n)
        if self.dictionary not in names:
            raise UsageError(f"expected an ArUco dictionary ({', '.join(names[:4])}, ...), got "
                             f"{self.dictionary!r}", param="dictionary")
        size = int(self.dictionary.rsplit("_", 1)[1])
        if size < (self.squares[0] * self.squares[1]) // 2:
            raise UsageError(f"{self.dictionary} has {size} markers, a {self.squares[0]}x"
                             f"{self.squares[1]} board needs "
                             f"{(self.squares[0] * self.squares[1]) // 2}", param="dictionary")

    def cv_board(self):
        """The board as OpenCV holds it.

        Returns
        -------
        cv2.aruco.CharucoBoard : squares, lengths and dictionary as this one's.
        """
        d = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.dictionary))
        return cv2.aruco.CharucoBoard(tuple(self.squares), self.square_m, self.marker_m, d)


def find_charuco_corners(image: np.ndarray, board: Charuco
                         ) -> tuple[np.ndarray, np.ndarray] | None:
    """The ChArUco corners one picture shows (at least 6), or None.

    Parameters
    ----------
    image : (H, W, 3) uint8 RGB or (H, W) uint8 grey.
    board : the board.

    Returns
    -------
    (object points (k, 3) float32 in the board's frame, pixels (k, 2) float32), or None.
    """
    grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    if min(grey.shape[:2]) < 16:
        return None
    cv_board = board.cv_board()
    try:
        corners, ids, _, _ = cv2.aruco.CharucoDetector(cv_board).detectBoard(grey)
        if corners is None or ids is None or len(ids) < 6:
            return None
        obj, img = cv_board.matchImagePoints(corners, ids)
    except cv2.error:
        return None
    return obj.reshape(-1, 3).astype(np.float32), img.reshape(-1, 2).astype(np.float32)


def board_corners(board: tuple[int, int], square_m: float) -> np.ndarray:
    """The inner corners in the board's frame, OpenCV's detection order (row by row).

    Parameters
    ----------
    board : (columns, rows) of inner corners.
    square_m : the side of a square, metres.

    Returns
    -------
    (columns x rows, 3) float32 : (i s, j s, 0), i fastest.
    """
    cols, rows = board
    j, i = np.mgrid[0:rows, 0:cols]
    pts = np.stack([i.ravel(), j.ravel(), np.zeros(i.size)], axis=-1) * square_m
    return pts.astype(np.float32)


# ----------------------------------------------------------------------------------------------
# the synthetic camera


@dataclass(frozen=True)
class BoardPose:
    """Where the board is, in OpenCV's camera frame (X right, Y down, Z forward; metres).

    Attributes
    ----------
    rvec : (3,) Rodrigues vector of camera_from_board, radians.
    tvec : (3,) the board frame's origin (its first inner corner's square corner) in the
        camera frame, metres.
    """

    rvec: tuple[float, float, float]
    tvec: tuple[float, float, float]


def _extent(board: tuple[int, int] | Charuco, square_m: float) -> tuple[float, np.ndarray]:
    """(the board's width in metres, its centre in the board's frame (3,))."""
    if isinstance(board, Charuco):
        sx, sy = board.squares
        return sx * board.square_m, np.array([sx / 2, sy / 2, 0.0]) * board.square_m
    cols, rows = board
    return (cols + 1) * square_m, np.array([(cols - 1) / 2, (rows - 1) / 2, 0.0]) * square_m


def default_board_poses(camera: Camera, board: tuple[int, int] | Charuco, square_m: float,
                        n: int = 10) -> list[BoardPose]:
    """`n` poses of the board that a calibration needs: tilted up to 35 degrees about both
    axes and spread over the frame, its corners near the frame's corners included, at a
    distance where the board fills about half the frame's width.

    Parameters
    ----------
    camera : the camera (its focal length and size set the distance and spread).
    board, square_m : the board's inner corners (or a `Charuco`) and square size.
    n : how many poses (the first is frontal and centred).

    Returns
    -------
    list of BoardPose
    """
    width_m, centre = _extent(board, square_m)
    dist = camera.fx * width_m / (0.5 * camera.width)
    poses = []
    rng = np.random.default_rng(7)
    spots = [(0.0, 0.0)] + [(math.cos(a), math.sin(a)) for a in
                             np.linspace(0, 2 * math.pi, max(n - 1, 1), endpoint=False)]
    for k in range(n):
        sx, sy = spots[k % len(spots)]
        tilt = np.radians([rng.uniform(-35, 35), rng.uniform(-35, 35), rng.uniform(-15, 15)])
        if k == 0:
            tilt = np.radians([8.0, -6.0, 3.0])
        rot, _ = cv2.Rodrigues(tilt)
        # the board's centre at this spot of the frame (up to a fifth of the frame out)
        z = dist * (1.0 + 0.15 * (k % 3))
        x = sx * 0.22 * camera.width / camera.fx * z
        y = sy * 0.2 * camera.height / camera.fy * z
        t = np.array([x, y, z]) - rot @ centre
        poses.append(BoardPose(tuple(float(v) for v in tilt), tuple(float(v) for v in t)))
    return poses


def _board_texture(board: tuple[int, int] | Charuco, px_per_square: int
                   ) -> tuple[np.ndarray, float]:
    """A float32 grey texture of the board with a one-square white margin, and where the
    board frame's origin is in it, in squares from its top-left corner."""
    margin = 1
    if isinstance(board, Charuco):
        sx, sy = board.squares
        img = board.cv_board().generateImage((sx * px_per_square, sy * px_per_square),
                                             marginSize=0)
        img = cv2.copyMakeBorder(img, px_per_square, px_per_square, px_per_square,
                                 px_per_square, cv2.BORDER_CONSTANT, value=255)
        return (0.06 + (0.85 - 0.06) * img.astype(np.float32) / 255.0), float(margin)
    cols, rows = board
    nx, ny = cols + 1, rows + 1       # squares
    tex = np.full(((ny + 2 * margin) * px_per_square, (nx + 2 * margin) * px_per_square),
                  0.85, np.float32)
    for j in range(ny):
        for i in range(nx):
            if (i + j) % 2 == 0:
                y0, x0 = (j + margin) * px_per_square, (i + margin) * px_per_square
                tex[y0:y0 + px_per_square, x0:x0 + px_per_square] = 0.06
    return tex, float(margin + 1)   # the first inner corner is one square in


def render_board_views(camera: Camera, board: tuple[int, int], square_m: float,
                       poses: Sequence[BoardPose], *, supersample: int = 3,
                       background: float = 0.45, noise_std: float = 0.0,
                       rng: np.random.Generator | None = None
                       ) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Pictures of a checkerboard by `camera` (its exact lens model and distortion), and where
    its inner corners truly are in each.

    Parameters
    ----------
    camera : the camera; its frames as delivered (a mirrored feed's images are mirrored, and
        its calibration is that of the mirrored images).
    board, square_m : inner corners (columns, rows) and the square's side, metres; or a
        `Charuco` (its own square size counts).
    poses : where the board is in each view (OpenCV's camera frame).
    supersample : rays per pixel along each axis (area-averaged).
    background : the grey (linear, 0..1) behind the board.
    noise_std : Gaussian noise added to the 8-bit codes' scale (1/255 = one code).
    rng : the noise's generator (default seeded with 0).

    Returns
    -------
    images : list of (H, W, 3) uint8 sRGB RGB frames.
    corners : list of (k, 2) float64 true corner pixels (x = col, y = row), OpenCV's order
        (every inner corner of the board), projected through the exact forward model.
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    s = int(supersample)
    w, h = camera.width, camera.height
    home = replace(camera, yaw_rad=0.0, pitch_rad=0.0, roll_rad=0.0)
    rows, cols = np.meshgrid((np.arange(h * s) + 0.5) / s - 0.5,
                             (np.arange(w * s) + 0.5) / s - 0.5, indexing="ij")
    rays = home.pixel_to_direction(rows, cols)
    rays_cv = rays * ([1.0, -1.0, 1.0] if camera.mirrored else [-1.0, -1.0, 1.0])
    px_sq = 48
    tex, origin = _board_texture(board, px_sq)
    if isinstance(board, Charuco):
        square_m = board.square_m
        obj = np.asarray(board.cv_board().getChessboardCorners(), np.float64).reshape(-1, 3)
    else:
        obj = board_corners(board, square_m).astype(np.float64)
    images, corners = [], []
    for pose in poses:
        rot, _ = cv2.Rodrigues(np.asarray(pose.rvec, np.float64))
        t = np.asarray(pose.tvec, np.float64)
        # the ray's point on the plane: board-frame origin o = -R^T t, direction R^T d
        d_b = rays_cv @ rot                  # (R^T d) for every ray, as rows
        o_b = -rot.T @ t
        lam = -o_b[2] / np.where(np.abs(d_b[..., 2]) > 1e-12, d_b[..., 2], 1e-12)
        hit = (lam > 0) & (rays_cv[..., 2] > 0)
        xb = o_b[0] + lam * d_b[..., 0]
        yb = o_b[1] + lam * d_b[..., 1]
        # board units -> texture pixels (the board frame's origin at `origin` squares in)
        map_x = ((xb / square_m + origin) * px_sq - 0.5).astype(np.float32)
        map_y = ((yb / square_m + origin) * px_sq - 0.5).astype(np.float32)
        map_x[~hit] = -1e6
        map_y[~hit] = -1e6
        grey = cv2.remap(tex, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                         borderValue=background)
        grey = cv2.resize(grey, (w, h), interpolation=cv2.INTER_AREA)
        code = linear_to_srgb(np.clip(grey, 0, 1))
        if noise_std > 0:
            code = code + rng.normal(0.0, noise_std, code.shape).astype(np.float32)
        img = np.clip(np.round(code * 255), 0, 255).astype(np.uint8)
        images.append(np.repeat(img[..., None], 3, axis=-1))
        cam_pts = obj @ rot.T + t
        dirs = cam_pts / np.linalg.norm(cam_pts, axis=1, keepdims=True)
        dirs_world = dirs * ([1.0, -1.0, 1.0] if camera.mirrored else [-1.0, -1.0, 1.0])
        r, c, _ = home.direction_to_pixel(dirs_world)
        corners.append(np.stack([c, r], axis=-1))
    return images, corners


# ----------------------------------------------------------------------------------------------
# calibration


def find_board_corners(image: np.ndarray, board: tuple[int, int]) -> np.ndarray | None:
    """The board's inner corners in one picture, sub-pixel, or None where it is not found.

    Parameters
    ----------
    image : (H, W, 3) uint8 RGB or (H, W) uint8 grey.
    board : (columns, rows) of inner corners.

    Returns
    -------
    (columns x rows, 2) float32 pixel positions (x = col, y = row; pixel centres at whole
        numbers), OpenCV's order; or None.
    """
    grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    if min(grey.shape[:2]) < 16:
        return None  # no board of 2 x 2 inner corners fits, and OpenCV's filters assert
    try:
        found, pts = cv2.findChessboardCornersSB(grey, board, flags=cv2.CALIB_CB_EXHAUSTIVE |
                                                 cv2.CALIB_CB_ACCURACY)
        if not found:
            found, pts = cv2.findChessboardCorners(
                grey, board, flags=cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
            if not found:
                return None
            pts = cv2.cornerSubPix(grey, pts, (5, 5), (-1, -1),
                                   (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 50, 1e-3))
    except cv2.error:
        return None
    return pts.reshape(-1, 2).astype(np.float32)


@dataclass(frozen=True, eq=False)
class Calibration:
    """A calibration's result.

    Attributes
    ----------
    camera : the calibrated camera (model, intrinsics, distortion, size).
    rms_px : the RMS reprojection error over every corner of every used view, pixels.
    views : the indices (into the images given) of the views used.
    detected : per used view, (k, 2) corner pixels as found.
    projected : per used view, (k, 2) the same corners reprojected by the fitted camera and
        pose.
    skipped : {index: reason} of the views not used.
    """

    camera: Camera
    rms_px: float
    views: list[int]
    detected: list[np.ndarray]
    projected: list[np.ndarray]
    skipped: dict[int, str] = field(default_factory=dict)

    @property
    def view_rms_px(self) -> list[float]:
        """The RMS reprojection error of each used view, pixels."""
        return [float(np.sqrt(np.mean(np.sum((d - p) ** 2, axis=1))))
                for d, p in zip(self.detected, self.projected)]


def calibrate_camera(images: Sequence[np.ndarray], board: tuple[int, int] | Charuco,
                     square_m: float, *,
                     model: str = "opencv", mirrored: bool = False,
                     names: Sequence[str] | None = None) -> Calibration:
    """Calibrate a camera from pictures of a checkerboard (module docstring).

    Parameters
    ----------
    images : the views, (H, W, 3) uint8 RGB or (H, W) uint8 grey, all of one size.
    board : (columns, rows) of inner corners, or a `Charuco` board.
    square_m : the side of a square, metres (it scales the poses only, not the intrinsics;
        a `Charuco` board's own counts).
    model : "opencv" (k1, k2, p1, p2, k3) or "fisheye" (k1..k4).
    mirrored : whether the pictures are a mirrored (selfie) feed's; the intrinsics are those
        of the pictures as given either way.
    names : the views' names for messages (default "view N").

    Returns
    -------
    Calibration

    Raises
    ------
    UsageError : an unknown model.
    InputError : pictures of different sizes, or fewer than `MIN_VIEWS` in which the board is
        found (the message says in which it was not), or a fit OpenCV cannot make.
    """
    if model not in ("opencv", "fisheye"):
        raise UsageError(f"expected a model 'opencv' or 'fisheye', got {model!r}",
                         param="model")
    names = list(names) if names is not None else [f"view {i + 1}" for i in range(len(images))]
    if not images:
        raise InputError("no pictures to calibrate from")
    size = images[0].shape[:2]
    for name, img in zip(names, images):
        if img.shape[:2] != size:
            raise InputError(f"{name} is {img.shape[1]}x{img.shape[0]}, {names[0]} "
                             f"{size[1]}x{size[0]}: calibrate one resolution at a time")
    objs, found, used, skipped = _board_views(images, board, square_m, names)
    h, w = size
    rms, k, dist, projected = _fit(model, objs, found, (w, h))
    camera = Camera.from_intrinsics(w, h, float(k[0, 0]), float(k[1, 1]), float(k[0, 2]),
                                    float(k[1, 2]), model=model,
                                    distortion=tuple(float(v) for v in dist), mirrored=mirrored)
    return Calibration(camera, float(rms), used, found, projected, skipped)


def _board_views(images, board, square_m: float, names: list[str]):
    """The board's corners in each picture: (object points, image points, the indices of the
    views used, {index: why skipped}); InputError where fewer than MIN_VIEWS show it."""
    charuco = isinstance(board, Charuco)
    label = (f"{board.squares[0]}x{board.squares[1]} ChArUco" if charuco
             else f"{board[0]}x{board[1]}")
    obj = None if charuco else board_corners(board, square_m)
    objs, found, used, skipped = [], [], [], {}
    for i, img in enumerate(images):
        if charuco:
            hit = find_charuco_corners(img, board)
            view_obj, pts = hit if hit is not None else (None, None)
        else:
            view_obj, pts = obj, find_board_corners(img, board)
        if pts is None:
            skipped[i] = f"no {label} board found"
            continue
        objs.append(view_obj)
        found.append(pts)
        used.append(i)
    if len(found) < MIN_VIEWS:
        missing = ", ".join(names[i] for i in skipped) or "none"
        raise InputError(f"the {label} board was found in {len(found)} of "
                         f"{len(images)} pictures (not in: {missing}); at least {MIN_VIEWS} "
                         "are needed: check the board's inner corners (one fewer than squares "
                         "each way) and show the whole board, tilted, in several places")
    return objs, found, used, skipped


def _fit(model: str, objs: list, found: list, size_wh: tuple[int, int]):
    """OpenCV's fit of the lens model to the views: (RMS px, K, distortion, each view's
    corners projected by the fit)."""
    try:
        if model == "opencv":
            rms, k, dist, rvecs, tvecs = cv2.calibrateCamera(objs, found, size_wh, None, None)
            dist = dist.ravel()[:5]
            projected = [cv2.projectPoints(o, r, t, k, dist)[0].reshape(-1, 2)
                         for o, r, t in zip(objs, rvecs, tvecs)]
        else:
            objs = [o.reshape(-1, 1, 3).astype(np.float64) for o in objs]
            imgs = [f.reshape(-1, 1, 2).astype(np.float64) for f in found]
            rms, k, dist, rvecs, tvecs = cv2.fisheye.calibrate(
                objs, imgs, size_wh, None, None,
                flags=cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW,
                criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-12))
            dist = dist.ravel()[:4]
            projected = [cv2.fisheye.projectPoints(o, r, t, k, dist)[0].reshape(-1, 2)
                         for o, r, t in zip(objs, rvecs, tvecs)]
    except cv2.error as exc:
        raise InputError(f"OpenCV could not fit a {model} camera to the {len(found)} views "
                         f"({str(exc).strip().splitlines()[-1]}): try more views, tilted more"
                         ) from None
    return rms, k, dist, projected
