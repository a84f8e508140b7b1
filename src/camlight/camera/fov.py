"""Apertures from what a user has: the ``--fov`` text "HxV" (`parse_fov`) and a diagonal field
of view (`apertures_from_diagonal`, through the lens model's own rule)."""

from __future__ import annotations

import math

from .._checks import choose
from ..errors import UsageError
from .lens import CAMERA_MODELS

__all__ = ["apertures_from_diagonal", "parse_fov"]


def parse_fov(text: str) -> tuple[float, float]:
    """'62x48' -> (62.0, 48.0) degrees, horizontal x vertical full apertures.

    A single number is refused: webcam sheets often give a diagonal field of view, and taking it
    for both apertures would quietly light the object from wrong directions.

    Parameters
    ----------
    text : "HxV" in degrees, the separator ``x``, ``X`` or ``*`` (the ``--fov`` flag's form).
        The values are not range-checked here; `Camera` checks them against its model.

    Returns
    -------
    fov_x_deg, fov_y_deg : the horizontal and vertical full apertures, degrees.

    Raises
    ------
    UsageError : not two numbers (``param="fov"``).
    """
    parts = text.lower().replace("*", "x").split("x")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f"expected DEGxDEG such as 62x48, got {text!r}", param="fov") from None
    if len(values) == 1:
        raise UsageError(f"give the horizontal and vertical apertures, HxV such as 62x48 "
                         f"(got {text!r}; a webcam's single figure is often its diagonal)",
                         param="fov")
    if len(values) != 2:
        raise UsageError(f"expected DEGxDEG such as 62x48, got {text!r}", param="fov")
    return values[0], values[1]


def apertures_from_diagonal(diagonal_rad: float, width: int, height: int,
                            model: str = "pinhole") -> tuple[float, float]:
    """The full horizontal and vertical apertures (radians) of a camera whose full diagonal
    aperture is `diagonal_rad`, for a `width` x `height` frame (square pixels).

    Parameters
    ----------
    diagonal_rad : the full diagonal aperture, radians, in (0, the model's `max_aperture`).
    width, height : the frame's size in pixels, each >= 1.
    model : a registered camera model's name (`CAMERA_MODELS`), "pinhole" by default.

    Returns
    -------
    fov_x_rad, fov_y_rad : the full horizontal and vertical apertures, radians (for `Camera`'s
        ``fov_x_rad`` and ``fov_y_rad``).

    Raises
    ------
    UsageError : an unknown model, an aperture out of range or a frame smaller than 1 x 1.

    Notes
    -----
    With the half-diagonal c = sqrt(w^2 + h^2) / 2 in pixels: a pinhole (rectilinear) camera
    has tan(fov_x / 2) = (w / 2c) tan(d / 2); an equidistant one, angle proportional to the
    distance from the centre, has fov_x = (w / 2c) d; the same with h for fov_y.

    Examples
    --------
    >>> [round(math.degrees(a), 1) for a in apertures_from_diagonal(math.radians(78), 16, 9)]
    [70.4, 43.3]
    """
    lens = CAMERA_MODELS[choose(model, CAMERA_MODELS, "camera model")]
    if not (math.isfinite(diagonal_rad) and 0 < diagonal_rad < lens.max_aperture):
        limit = round(math.degrees(lens.max_aperture))
        raise UsageError(f"expected an aperture in (0, {lens.max_aperture:.4g}) radians "
                         f"(0 to {limit} degrees) for a {model} camera, got {diagonal_rad:g}",
                         param="diagonal_rad")
    if width < 1 or height < 1:
        raise UsageError(f"expected a frame size >= 1x1, got {width}x{height}")
    return lens.apertures_from_diagonal(diagonal_rad, width, height)
