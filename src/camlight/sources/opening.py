"""`open_source`: one ``--source`` text (a camera index, a stream's URL, a video, an image glob
or folder, ``sim:PANORAMA``) to its opened `Source`.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError, UsageError
from ..io import HDR_EXTENSIONS, LDR_EXTENSIONS
from .base import Source
from .cameras import CameraSource
from .files import ImageSequenceSource, _image_paths
from .options import SourceOptions
from .simulated import SimulatedSource
from .streams import StreamSource
from .video import VideoSource

__all__ = [
    "open_source",
]


def open_source(spec: str | int, options: SourceOptions | None = None, *,
                loop: bool = False) -> Source:
    """Open the source that `spec` names (see the module docstring).

    Parameters
    ----------
    spec : a camera index (``0``), a URL (``rtsp://...``), a video file, an image glob or a
        folder, an image file, or ``sim:PANORAMA`` (``sim:demo``).
    options : what the user states about the source (size, frame rate, camera model); None:
        the defaults.
    loop : a video file starts over at its end instead of ending.

    Returns
    -------
    Source : opened, its `width` and `height` known (a camera, stream, video or image
        sequence has read its first frame to learn them).

    Raises
    ------
    UsageError
        If `spec` is empty.
    InputError
        A file or glob that is missing or cannot be decoded.
    SourceOpenError
        A camera or stream that does not open or sends no first frame.
    """
    options = options or SourceOptions()
    spec = str(spec).strip()
    if not spec:
        raise UsageError("empty; expected a camera index, a video, an image glob or "
                         "sim:PANORAMA", param="spec")
    if spec.isdigit():
        return CameraSource(int(spec), options)
    if spec.startswith("sim:"):
        return SimulatedSource(spec[4:], options)
    if "://" in spec:
        return StreamSource(spec, options)
    if any(c in spec for c in "*?[") or Path(spec).is_dir():
        paths = _image_paths(spec)
        if not paths:
            raise InputError(f"{spec}: no image files match")
        return ImageSequenceSource(paths, options, spec)
    if Path(spec).suffix.lower() in LDR_EXTENSIONS + HDR_EXTENSIONS:
        if not Path(spec).exists():
            raise InputError(f"{spec}: no such file")
        return ImageSequenceSource([Path(spec)], options, spec)
    return VideoSource(spec, options, loop=loop)
