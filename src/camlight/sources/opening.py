"""`open_source`: one ``--source`` text (a camera index, a stream's URL, a video, an image glob
or folder, ``sim:PANORAMA``, or an address a registered source claims) to its opened `Source`.

An address that starts with a prefix of `SOURCE_SCHEMES` goes to that prefix's opener, before
anything else is tried: ``sim:`` is registered here, and a new source (a phone over WebRTC,
say) claims its own (``webrtc://``) with `register_source_scheme` in its own module, which
``sources/__init__.py`` imports. Any other ``scheme://`` address is a network stream if FFmpeg
reads the scheme (`streams.STREAM_SCHEMES`), else a `UsageError` that names the schemes read.

>>> sorted(SOURCE_SCHEMES)
['sim:']
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ..errors import InputError, UsageError
from ..io import HDR_EXTENSIONS, LDR_EXTENSIONS
from .base import Source
from .cameras import CameraSource
from .files import ImageSequenceSource, _image_paths
from .options import SourceOptions
from .simulated import SimulatedSource
from .streams import STREAM_SCHEMES, StreamSource
from .video import VideoSource

__all__ = [
    "SOURCE_SCHEMES",
    "SourceOpener",
    "open_source",
    "register_source_scheme",
]


#: what opens the addresses of one prefix: (the whole ``--source`` text, the options) -> the
#: opened `Source`, its `width` and `height` known
SourceOpener = Callable[[str, SourceOptions], Source]

#: openers by address prefix (`register_source_scheme`); `open_source` tries them, the
#: longest prefix first, before cameras, streams and files
SOURCE_SCHEMES: dict[str, SourceOpener] = {}


def register_source_scheme(prefix: str, opener: SourceOpener) -> SourceOpener:
    """Give the addresses that start with `prefix` to `opener`, replacing any opener
    registered for that prefix.

    Parameters
    ----------
    prefix : what the addresses start with, as written (case counts): ``"webrtc://"``,
        ``"sim:"``.
    opener : called with the whole address and the `SourceOptions`; returns the opened
        `Source` (a class whose ``__init__(spec, options)`` opens it will do), or raises a
        `camlight.errors.CamlightError` that says why not (`base.SourceOpenError` for a
        device or peer that does not answer).

    Returns
    -------
    SourceOpener : `opener` itself.

    Raises
    ------
    ValueError
        If `prefix` is empty, or all digits (those are camera indices).
    """
    if not prefix or prefix.isdigit():
        raise ValueError(f"source scheme {prefix!r}: empty, or a camera index")
    SOURCE_SCHEMES[prefix] = opener
    return opener


def _open_simulated(spec: str, options: SourceOptions) -> Source:
    """``sim:PANORAMA`` (``sim:`` or ``sim:demo``: the shipped panorama)."""
    return SimulatedSource(spec[len("sim:"):], options)


register_source_scheme("sim:", _open_simulated)


def _registered(spec: str) -> SourceOpener | None:
    """The opener of the longest registered prefix that `spec` starts with, or None."""
    for prefix in sorted(SOURCE_SCHEMES, key=len, reverse=True):
        if spec.startswith(prefix):
            return SOURCE_SCHEMES[prefix]
    return None


def _stream(spec: str, options: SourceOptions) -> Source:
    """A ``scheme://`` address no registered source claims: a stream if FFmpeg reads the
    scheme, else the one line that says which schemes are read."""
    scheme = spec.split("://", 1)[0]
    if scheme.lower() in STREAM_SCHEMES:
        return StreamSource(spec, options)
    streams = ", ".join(f"{s}://" for s in STREAM_SCHEMES)
    others = ", ".join(sorted(SOURCE_SCHEMES))
    raise UsageError(f"no source reads {scheme}:// addresses; the schemes read are {streams} "
                     f"(network streams, through FFmpeg) and {others}", param="spec",
                     value=spec)


def open_source(spec: str | int, options: SourceOptions | None = None, *,
                loop: bool = False) -> Source:
    """Open the source that `spec` names (see the module docstring).

    Parameters
    ----------
    spec : a camera index (``0``), a stream's URL (``rtsp://...``), a video file, an image
        glob or a folder, an image file, ``sim:PANORAMA`` (``sim:demo``), or an address a
        registered source claims (`SOURCE_SCHEMES`).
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
        If `spec` is empty, or a ``scheme://`` address that neither a registered source nor
        the stream reader reads.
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
    opener = _registered(spec)
    if opener is not None:
        return opener(spec, options)
    if spec.isdigit():
        return CameraSource(int(spec), options)
    if "://" in spec:
        return _stream(spec, options)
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
