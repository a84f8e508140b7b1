"""`Response`: a camera's measured response as a per-channel table f⁻¹ (sRGB's by default),
and its JSON file (`response_document`, `write_response`, `read_response`; through io)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..colour import SRGB_DECODE_LUT
from ..errors import InputError
from ..io import read_json, write_json
from .trust import _as_codes, _lookup

__all__ = ["ANCHOR_CODE", "Response", "read_response", "response_document", "write_response"]


#: the scale of a calibrated response: code 128 maps to sRGB's linear value there, so a frame
#: linearized by its own curve comes out in the units the sRGB assumption would have given it
#: at mid grey (docs/hdr.md, "Response curve")
ANCHOR_CODE = 128


@dataclass(frozen=True, eq=False)
class Response:
    """A camera's response curve: the relative linear value f⁻¹(z) of each 8-bit code z.

    Attributes
    ----------
    table : (256, 3) float32, per channel, non-decreasing, finite, with table[255] > table[0];
        a (256,) table is used for every channel. The units are the frame's (sRGB: code 255 is
        1.0); a calibrated curve may have any positive scale.
    name : what it is, for messages and JSON (``"srgb"`` for the default).

    Raises
    ------
    InputError
        On construction, for a table of the wrong shape, with negative or non-finite values,
        or falling anywhere as the code rises.
    """

    table: np.ndarray
    name: str = "custom"

    def __post_init__(self) -> None:
        table = np.asarray(self.table, dtype=np.float64)
        if table.ndim == 1:
            table = np.repeat(table[:, None], 3, axis=1)
        if table.shape != (256, 3):
            raise InputError(f"response {self.name!r}: expected 256 values per channel, got "
                             f"an array of shape {np.shape(self.table)}")
        if not np.all(np.isfinite(table)) or np.any(table < 0):
            raise InputError(f"response {self.name!r}: values must be finite and >= 0")
        if np.any(np.diff(table, axis=0) < 0) or np.any(table[-1] <= table[0]):
            raise InputError(f"response {self.name!r} is not monotonic: the linear value must "
                             "not fall as the code rises")
        table = table.astype(np.float32)
        table.flags.writeable = False
        object.__setattr__(self, "table", table)

    @classmethod
    def srgb(cls) -> Response:
        """The sRGB transfer function (IEC 61966-2-1), the default for webcams.

        Returns
        -------
        Response : named ``"srgb"``; code 255 is 1.0.
        """
        return _SRGB

    def linearize(self, codes: np.ndarray) -> np.ndarray:
        """8-bit codes (..., 3) uint8 -> relative linear values (..., 3) float32.

        Parameters
        ----------
        codes : (..., 3) uint8 RGB codes.

        Returns
        -------
        (..., 3) float32 f⁻¹(z) per channel, in the table's units.

        Raises
        ------
        InputError
            If `codes` is not uint8 with three channels last.

        Examples
        --------
        >>> float(Response.srgb().linearize(np.full((1, 1, 3), 255, np.uint8))[0, 0, 0])
        1.0
        """
        return _lookup(_as_codes(codes), self.table)

    def to_dict(self) -> dict:
        """The curve as JSON-ready values.

        Returns
        -------
        dict : {"name": str, "table": 256 lists [r, g, b]}.
        """
        return {"name": self.name, "table": self.table.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> Response:
        """The curve `to_dict` wrote (any mapping with a 256-entry "table").

        Parameters
        ----------
        data : {"table": (256, 3) or (256,) values, "name": optional str}.

        Returns
        -------
        Response

        Raises
        ------
        InputError
            If "table" is missing or not a valid response table.
        """
        try:
            return cls(np.asarray(data["table"], dtype=np.float64), str(data.get("name", "custom")))
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError(f"not a camlight response curve: {exc}") from None


_SRGB = Response(np.repeat(SRGB_DECODE_LUT[:, None], 3, axis=1), "srgb")


def response_document(response: Response, extra: dict | None = None) -> dict:
    """A response curve as its JSON file holds it: name, table (256 x [r, g, b]), the anchor
    code, and `extra` (how it was made).

    Parameters
    ----------
    response : the curve.
    extra : more keys (they override the curve's).

    Returns
    -------
    dict : JSON-ready.
    """
    return {**response.to_dict(), "anchor_code": ANCHOR_CODE, **(extra or {})}


def write_response(path, response: Response, extra: dict | None = None):
    """Write a response curve as JSON (atomically; `response_document`).

    Parameters
    ----------
    path : the JSON file to write.
    response : the curve.
    extra : more keys (they override the curve's).

    Returns
    -------
    Path : the file written (camlight.io.write_json).
    """
    return write_json(path, response_document(response, extra))


def read_response(path) -> Response:
    """Read a response curve written by `write_response` (or any JSON with a 256-entry
    "table").

    Parameters
    ----------
    path : the JSON file.

    Returns
    -------
    Response : named by the file's "name", else by the file's stem.

    Raises
    ------
    InputError
        For a missing, unreadable or non-monotonic file.
    """
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such response file")
    data = read_json(path, "a camlight response curve")
    try:
        return Response.from_dict({**data, "name": data.get("name", path.stem)})
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    except (TypeError, ValueError, KeyError, AttributeError) as exc:
        raise InputError(f"{path}: not a camlight response curve ({exc})") from None
