"""Reading and writing images and files: .hdr, .exr, .png, .jpg, .json, CAMERA.json and the
package's data files; arrays in, arrays out (no module of camlight's models is imported here:
the panorama loader is `camlight.envmap.read_panorama`, the prior's file
`camlight.extrapolation.read_prior`).

Arrays in memory are RGB; OpenCV's BGR order is converted here and nowhere else. Every write
goes to a temporary file in the same folder and is renamed into place, so a reader never sees a
half-written file.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import re
import shutil
import struct
import tempfile
import threading
from collections.abc import Callable, Iterator, Sequence
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

import cv2
import numpy as np

from ._checks import as_image
from .colour import SRGB_DECODE_LUT, srgb_to_linear, to_preview
from .camera import Camera
from .errors import CamlightError, InputError, UsageError

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

__all__ = [
    "CAMERA_FORMAT",
    "CAMERA_VERSION",
    "HDR_EXTENSIONS",
    "MAX_IMAGE_PIXELS",
    "DEMO_PANORAMA_FILE",
    "PRIOR_FILE",
    "TEMP_PREFIX",
    "atomic_write",
    "atomic_write_all",
    "camera_document",
    "check_image_data",
    "check_readable",
    "check_writable",
    "clean_stale_temporaries",
    "content_digest",
    "data_file",
    "image_header_size",
    "json_depth",
    "make_out_folder",
    "native_stderr_captured",
    "read_camera",
    "read_frame",
    "read_hdr_image",
    "read_json",
    "write_camera",
    "write_exr_file",
    "write_folder",
    "write_hdr_image",
    "write_json",
    "write_png",
]

HDR_EXTENSIONS = (".exr", ".hdr")
LDR_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")

#: the most pixels an input image may have (128 Mi: a 16384 x 8192 panorama is 1.5 GiB as float)
MAX_IMAGE_PIXELS = 1 << 27

#: every temporary file or folder camlight makes starts with this, then its process id
TEMP_PREFIX = ".camlight-tmp-"
_TEMP_NAME = re.compile(re.escape(TEMP_PREFIX) + r"(\d+)-")


def temp_prefix(name: str = "") -> str:
    """The prefix of a temporary of this process: `.camlight-tmp-<pid>-<name>.`"""
    return f"{TEMP_PREFIX}{os.getpid()}-{name}."


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, owned by someone else
        return True
    return True


def clean_stale_temporaries(folder: str | os.PathLike) -> int:
    """Remove the temporaries (files and folders named `.camlight-tmp-<pid>-...`) that a camlight
    process killed mid-write (SIGKILL, power loss) left in `folder`: those whose process is gone.
    Nothing else is touched.

    Parameters
    ----------
    folder : the folder to clean (not recursed into; an unreadable one is left alone).

    Returns
    -------
    int : how many were removed.
    """
    folder = Path(folder)
    removed = 0
    try:
        entries = list(folder.iterdir())
    except OSError:
        return 0
    for entry in entries:
        match = _TEMP_NAME.match(entry.name)
        if not match or _pid_alive(int(match.group(1))):
            continue
        try:
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry)
            else:
                entry.unlink()
            removed += 1
        except OSError:
            pass
    return removed


_FD2_LOCK = threading.RLock()


class _ThreadStdout:
    """sys.stdout while native code runs: writes from the threads in `capturing` (the OpenEXR
    binding prints its warnings through Python's stdout) go to their buffer, every other
    thread's to the real stdout, so that a --jsonl line written meanwhile is not lost."""

    def __init__(self, real):
        self.real = real
        self.capturing: dict[int, list[str]] = {}

    def write(self, text):
        buf = self.capturing.get(threading.get_ident())
        if buf is None:
            return self.real.write(text)
        buf.append(text)
        return len(text)

    def __getattr__(self, name):
        return getattr(self.real, name)


@contextlib.contextmanager
def _python_stdout_captured(into: list[str]) -> Iterator[None]:
    import sys

    with _FD2_LOCK:
        proxy = sys.stdout if isinstance(sys.stdout, _ThreadStdout) else None
        if proxy is None:
            proxy = _ThreadStdout(sys.stdout)
            sys.stdout = proxy
        me = threading.get_ident()
        proxy.capturing[me] = into
    try:
        yield
    finally:
        with _FD2_LOCK:
            proxy.capturing.pop(me, None)
            if not proxy.capturing and sys.stdout is proxy:
                sys.stdout = proxy.real


@contextlib.contextmanager
def native_stderr_captured() -> Iterator[list[str]]:
    """Capture what native libraries (libpng, libjpeg, OpenEXR, FFmpeg) print on file
    descriptor 2, and what the OpenEXR binding prints through Python's stdout, while the block
    runs; the list it yields holds that text afterwards. camlight says what failed in one line
    of its own, so their chatter must not reach the terminal (nor a --jsonl stdout).

    Yields
    ------
    list of str : empty inside the block; the captured text once it ends.
    """
    import sys

    captured: list[str] = []
    printed: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):
        with _python_stdout_captured(printed):
            yield captured
        captured.extend(printed)
        return
    with _FD2_LOCK, tempfile.TemporaryFile() as sink, _python_stdout_captured(printed):
        os.dup2(sink.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            captured.append(sink.read().decode("utf-8", "replace"))
            captured.extend(printed)


def _native_note(captured: list[str]) -> str:
    """The first line of native chatter, for an error message ("" if none)."""
    text = " ".join(line.strip() for line in "".join(captured).splitlines() if line.strip())
    return f"; {text[:160]}" if text else ""


def _check_pixels(path: Path | str, width: int, height: int) -> None:
    if width * height > MAX_IMAGE_PIXELS:
        raise InputError(f"{path}: {width}x{height} pixels is more than camlight reads "
                         f"({MAX_IMAGE_PIXELS // (1 << 20)} Mi pixels): a corrupt or hostile "
                         "header, or scale the image down first")


def check_image_data(data: bytes | np.ndarray, name: str | os.PathLike = "image") -> None:
    """Refuse (`InputError` naming `name`) encoded image bytes whose header claims more than
    MAX_IMAGE_PIXELS, before a decoder allocates them: the decompression-bomb guard that
    `decode_image` applies, for bytes that come from elsewhere (a server's upload).

    Parameters
    ----------
    data : the encoded image (bytes, or a uint8 array of them).
    name : what the messages call it (a path, or ``"frame"``).

    Raises
    ------
    InputError
        If the header claims more than MAX_IMAGE_PIXELS pixels.
    """
    size = image_header_size(data)
    if size is not None:
        _check_pixels(name, *size)


#: the image header formats `image_header_size` reads (OpenCV decodes these and a few more;
#: for the others its own limit, 2^30 pixels, is the guard, and the decoded size is checked)
HEADER_FORMATS = ("PNG", "Radiance HDR", "JPEG", "WebP", "TIFF", "BMP", "GIF", "PNM/PAM/PFM",
                  "Sun raster", "JPEG 2000", "AVIF")


def image_header_size(data: bytes | np.ndarray) -> tuple[int, int] | None:
    """(width, height) that an encoded image's header claims, read without decoding it, for
    the formats of HEADER_FORMATS; None for another format or a header too broken to read
    (the decoder then refuses it or decodes it, and the decoded size is checked).

    Read ourselves rather than by setting OPENCV_IO_MAX_IMAGE_PIXELS, which OpenCV reads once
    when it loads and which would change the environment of every program importing camlight.

    Parameters
    ----------
    data : the encoded image (bytes, or a uint8 array of them); its first 4 KiB are read,
        more only where a format puts its size further in (TIFF's directory).

    Returns
    -------
    tuple[int, int] | None : (width, height) in pixels, or None.
    """
    buf = memoryview(np.ascontiguousarray(data, dtype=np.uint8).reshape(-1)) \
        if isinstance(data, np.ndarray) else memoryview(data)
    head = bytes(buf[:4096])
    try:
        return _header_size(head, buf)
    except (struct.error, IndexError, ValueError):
        return None


def _u(fmt: str, head: bytes | memoryview, at: int) -> int:
    return struct.unpack_from(fmt, head, at)[0]


def _header_size(head: bytes, buf: memoryview) -> tuple[int, int] | None:
    if head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR":
        return struct.unpack(">II", head[16:24])
    if head[:2] == b"#?":  # Radiance
        match = re.search(rb"\n([-+][YX]) (\d+) ([-+][YX]) (\d+)\s*\n", head)
        if match:
            a, b = int(match.group(2)), int(match.group(4))
            return (b, a) if match.group(1).endswith(b"Y") else (a, b)
        return None
    if head[:2] == b"\xff\xd8":
        return _jpeg_size(buf)
    if head[:4] == b"RIFF" and head[8:12] == b"WEBP":
        chunk = head[12:16]
        if chunk == b"VP8 " and head[23:26] == b"\x9d\x01\x2a":
            return _u("<H", head, 26) & 0x3FFF, _u("<H", head, 28) & 0x3FFF
        if chunk == b"VP8L" and head[20] == 0x2F:
            bits = _u("<I", head, 21)
            return (bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1
        if chunk == b"VP8X":
            return (int.from_bytes(head[24:27], "little") + 1,
                    int.from_bytes(head[27:30], "little") + 1)
        return None
    if head[:4] in (b"II*\x00", b"MM\x00*", b"II+\x00", b"MM\x00+"):
        return _tiff_size(buf)
    if head[:2] == b"BM":
        if _u("<I", head, 14) == 12:  # BITMAPCOREHEADER
            return _u("<H", head, 18), _u("<H", head, 20)
        return abs(_u("<i", head, 18)), abs(_u("<i", head, 22))
    if head[:6] in (b"GIF87a", b"GIF89a"):
        return _u("<H", head, 6), _u("<H", head, 8)
    if head[:1] == b"P" and head[1:2] in b"1234567fF" and head[1:2]:
        return _pnm_size(head)
    if head[:4] == b"\x59\xa6\x6a\x95":  # Sun raster
        return _u(">I", head, 4), _u(">I", head, 8)
    if head[:12] == b"\x00\x00\x00\x0cjP  \r\n\x87\n":  # JPEG 2000 (JP2): the ihdr box
        at = head.find(b"ihdr")
        return (_u(">I", head, at + 8), _u(">I", head, at + 4)) if at >= 0 else None
    if head[:4] == b"\xff\x4f\xff\x51":  # JPEG 2000 codestream: SIZ
        return (_u(">I", head, 8) - _u(">I", head, 16), _u(">I", head, 12) - _u(">I", head, 20))
    if head[4:8] == b"ftyp" and head[8:12] in (b"avif", b"avis", b"mif1", b"msf1"):
        return _avif_size(bytes(buf[:1 << 16]))
    return None


def _jpeg_size(buf: memoryview) -> tuple[int, int] | None:
    """The frame header (SOFn) of a JPEG, found by walking its marker segments."""
    at, n = 2, len(buf)
    while at + 4 <= n:
        if buf[at] != 0xFF:
            return None
        marker = buf[at + 1]
        if marker == 0xFF:  # fill byte
            at += 1
            continue
        if marker in (0x01, 0xD8) or 0xD0 <= marker <= 0xD7:  # no length
            at += 2
            continue
        if marker in (0xD9, 0xDA):  # end, or scan data before any frame header
            return None
        length = _u(">H", buf, at + 2)
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
            return _u(">H", buf, at + 7), _u(">H", buf, at + 5)
        at += 2 + length
    return None


def _tiff_size(buf: memoryview) -> tuple[int, int] | None:
    """ImageWidth (256) and ImageLength (257) of a TIFF's first page (classic or BigTIFF)."""
    e = "<" if bytes(buf[:2]) == b"II" else ">"
    big = _u(e + "H", buf, 2) == 43
    ifd = _u(e + "Q", buf, 8) if big else _u(e + "I", buf, 4)
    count = _u(e + "Q", buf, ifd) if big else _u(e + "H", buf, ifd)
    entry, first = (20, ifd + 8) if big else (12, ifd + 2)
    kinds = {3: "H", 4: "I", 16: "Q"}
    found: dict[int, int] = {}
    for i in range(min(int(count), 4096)):
        at = first + i * entry
        tag, kind = _u(e + "H", buf, at), _u(e + "H", buf, at + 2)
        if tag in (256, 257) and kind in kinds:
            found[tag] = _u(e + kinds[kind], buf, at + (12 if big else 8))
    return (found[256], found[257]) if len(found) == 2 else None


def _pnm_size(head: bytes) -> tuple[int, int] | None:
    """Width and height of a PBM/PGM/PPM/PFM header (P1-P6, Pf/PF) or a PAM one (P7)."""
    if head[1:2] == b"7":
        w = re.search(rb"\nWIDTH\s+(\d+)", head)
        h = re.search(rb"\nHEIGHT\s+(\d+)", head)
        return (int(w.group(1)), int(h.group(1))) if w and h else None
    text = re.sub(rb"#[^\n]*", b" ", head[2:512])
    tokens = text.split()
    return int(tokens[0]), int(tokens[1])


def _avif_size(head: bytes) -> tuple[int, int] | None:
    """The largest image spatial extent (ispe) an AVIF (ISO BMFF) declares."""
    sizes, at = [], head.find(b"ispe")
    while at >= 0:
        sizes.append((_u(">I", head, at + 8), _u(">I", head, at + 12)))
        at = head.find(b"ispe", at + 4)
    return max(sizes, key=lambda s: s[0] * s[1]) if sizes else None


def decode_image(path: str | os.PathLike, flags: int = cv2.IMREAD_UNCHANGED) -> np.ndarray:
    """Read an image file with OpenCV (BGR order, its own dtype), refusing bombs and corrupt
    files with one `InputError` and keeping the codecs' chatter off stderr."""
    path = Path(path)
    check_readable(path)
    try:
        data = np.fromfile(str(path), dtype=np.uint8)
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    check_image_data(data, path)
    image, note = None, ""
    if data.size:
        with native_stderr_captured() as chatter:
            try:
                image = cv2.imdecode(data, flags)
            except cv2.error as exc:
                note = f"; {str(exc).strip().splitlines()[-1][:160]}"
            except MemoryError:
                note = "; not enough memory for its size"
        note = note or _native_note(chatter)
    if image is None or image.size == 0:
        raise InputError(f"{path}: not an image OpenCV can decode (empty, truncated or not an "
                         f"image{note})")
    _check_pixels(path, image.shape[1], image.shape[0])
    return image


def _read_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: the permissions of a new file, as open() would give it (mkstemp alone gives 0600)
_FILE_MODE = 0o666 & ~_read_umask()


def atomic_write(path: str | os.PathLike, write: Callable[[str], None]) -> Path:
    """Call `write(tmp_path)` on a temporary file beside `path`, then rename it onto `path`.

    The file gets the permissions a plain open() would give it, so that readers running as
    other users see it too.

    Parameters
    ----------
    path : the file to write (its folder is created if needed).
    write : writes the content to the temporary path it is given.

    Returns
    -------
    Path : `path`.

    Raises
    ------
    InputError
        If the file cannot be written (`path` is then as it was).
    """
    return atomic_write_all([(path, write)])[0]


def atomic_write_all(items: Sequence[tuple[str | os.PathLike, Callable[[str], None]]]
                     ) -> list[Path]:
    """`atomic_write` for several files, all or nothing: every file is written to its temporary
    first, and only when all are complete are they renamed into place. A failure (a full disk,
    a codec's error) leaves every target as it was and raises `InputError` naming the file.

    Parameters
    ----------
    items : (path, write) pairs, as for `atomic_write`.

    Returns
    -------
    list of Path : the paths, in order.

    Raises
    ------
    InputError
        Naming the file that could not be written.
    """
    staged: list[tuple[Path, str]] = []
    try:
        for path, write in items:
            path = Path(path)
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                fd, tmp = tempfile.mkstemp(prefix=temp_prefix(path.stem), suffix=path.suffix,
                                           dir=path.parent)
            except OSError as exc:
                raise InputError(f"{path}: cannot be written ({exc.strerror or exc})") from None
            os.close(fd)
            staged.append((path, tmp))
            try:
                with native_stderr_captured() as chatter:
                    write(tmp)
                os.chmod(tmp, _FILE_MODE)
            except InputError as exc:  # named after the file, not its temporary
                raise InputError(str(exc).replace(tmp, str(path))) from None
            except OSError as exc:
                raise InputError(f"{path}: cannot be written ({exc.strerror or exc})") from None
            except Exception as exc:  # a codec's own error type (OpenEXR raises RuntimeError)
                text = " ".join(str(exc).replace(tmp, str(path)).split())[:160] or \
                    type(exc).__name__
                if os.path.exists(tmp) and _disk_full(tmp):
                    text = "no space left on the device"
                raise InputError(f"{path}: cannot be written ({text}"
                                 f"{_native_note(chatter) if not str(exc).strip() else ''})"
                                 ) from None
        for path, tmp in staged:
            os.replace(tmp, path)
        done = [path for path, _ in staged]
        staged = []
        return done
    finally:
        for _, tmp in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)


def _disk_full(tmp: str) -> bool:
    try:
        st = os.statvfs(os.path.dirname(tmp) or ".")
    except OSError:
        return False
    return st.f_bavail * st.f_frsize < (1 << 20)


def write_folder(path: str | os.PathLike, fill: Callable[[Path], None], *,
                 last: str | None = None, stale: Callable[[str], bool] | None = None,
                 shared_permissions: bool = False) -> list[Path]:
    """Write a folder's files all or nothing: the one folder writer (estimates, exports).

    `fill(tmp)` writes the files into a fresh temporary folder made inside `path` (so that
    every move stays on its filesystem); they then move into `path` one by one, each atomic,
    in name order with `last` (a marker file) last. Earlier files `stale(name)` selects that
    the new set did not write are removed after. A failure leaves `path` as it was (a folder
    this call made is removed again if still empty). With `shared_permissions` the files get
    the usual 0666 & ~umask instead of the 0600 of `atomic_write`'s temporaries.

    Parameters
    ----------
    path : the folder (created with its parents if needed).
    fill : writes the files into the temporary folder it is given (sub-folders are not
        moved).
    last : the name of the file to move last (a marker that the set is complete), or None.
    stale : selects the names of earlier files to remove when the new set lacks them, or None
        to remove nothing.
    shared_permissions : give the files 0666 & ~umask.

    Returns
    -------
    list of Path : the files written, in the order they moved.

    Raises
    ------
    InputError
        If `path` is a file or cannot be created, or `fill` fails with an `InputError` (its
        message names the file in `path`, not in the temporary).
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder")
    created = not path.exists()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{path}: cannot create the folder ({exc.strerror or exc})") from None
    clean_stale_temporaries(path)
    umask = os.umask(0)
    os.umask(umask)
    tmp = None
    done = False
    try:
        tmp = Path(tempfile.mkdtemp(prefix=temp_prefix(), dir=path))
        try:
            fill(tmp)
        except InputError as exc:
            raise InputError(str(exc).replace(str(tmp), str(path))) from None
        new = sorted((f for f in tmp.iterdir() if f.is_file()),
                     key=lambda f: (f.name == last, f.name))
        if shared_permissions:
            for file in new:
                os.chmod(file, 0o666 & ~umask)
        old = set() if stale is None else {e.name for e in path.iterdir()
                                            if e.name != tmp.name and stale(e.name)}
        written = []
        for file in new:
            os.replace(file, path / file.name)
            written.append(path / file.name)
        for name in sorted(old - {f.name for f in new}):
            (path / name).unlink(missing_ok=True)
        done = True
        return written
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if created and not done:
            try:
                path.rmdir()  # only if still empty
            except OSError:
                pass


def make_out_folder(folder: str | os.PathLike, param: str = "folder") -> Path:
    """The output folder `folder`, created with its parents if needed; a path that is a file,
    or a folder the system refuses to make, is one `UsageError` / `InputError` naming `param`
    and the path.

    Parameters
    ----------
    folder : the folder.
    param : the caller's name for the folder in messages (``"out_dir"``; the command line
        shows its flag instead).

    Returns
    -------
    Path : `folder`, existing.

    Raises
    ------
    UsageError
        If `folder` exists and is not a folder.
    InputError
        If it cannot be created.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise UsageError("exists and is not a folder", param=param, value=folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the folder ({exc.strerror or exc})", param=param,
                         value=folder) from None
    return folder


def check_writable(path: str | os.PathLike, kind: str = "file") -> Path:
    """Raise `InputError` unless `path` can be written as a "file", a "folder", or "either":
    checked before any work, so that a long run does not end by failing to write its result.

    Nothing is created: the nearest existing ancestor must be a writable folder.

    Parameters
    ----------
    path : the output path.
    kind : "file", "folder" or "either".

    Returns
    -------
    Path : `path`.

    Raises
    ------
    UsageError
        For an empty path.
    InputError
        If `path` is of the other kind, or its nearest existing ancestor is not a writable
        folder.
    """
    if str(path) == "":
        raise UsageError("an empty output path; give a file or folder name")
    path = Path(path)
    if kind == "folder" and path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder")
    if kind == "file" and path.is_dir():
        raise InputError(f"{path}: is a folder; expected a file name")
    parent = path if kind == "folder" else path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise InputError(f"{path}: cannot be created, {parent} is not a folder")
    if not os.access(parent, os.W_OK):
        raise InputError(f"{path}: no permission to write in {parent}")
    return path


def check_readable(path: Path) -> None:
    """Refuse a path that is not an existing file, before a reader opens it.

    Parameters
    ----------
    path : the file.

    Raises
    ------
    InputError
        If nothing is at `path`, or a folder or other non-file is.
    """
    if not path.exists():
        raise InputError(f"{path}: no such file")
    if not path.is_file():
        raise InputError(f"{path}: not a file")


# -- EXR (the OpenEXR package; OpenCV's wheel has no EXR codec) -----------------------------

def _read_exr(path: Path) -> np.ndarray:
    import OpenEXR

    try:
        with open(path, "rb") as f:
            magic = f.read(4)
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if magic != b"\x76\x2f\x31\x01":
        raise InputError(f"{path}: not an OpenEXR file (its first bytes are not EXR's; a file "
                         "of another type named .exr?)")
    try:
        with native_stderr_captured():
            with OpenEXR.File(str(path), header_only=True) as f:
                (x0, y0), (x1, y1) = f.header()["dataWindow"]
        _check_pixels(path, int(x1) - int(x0) + 1, int(y1) - int(y0) + 1)
        with native_stderr_captured(), OpenEXR.File(str(path)) as f:
            channels = f.channels()
            if "RGB" in channels:
                rgb = np.asarray(channels["RGB"].pixels)
            elif "RGBA" in channels:
                rgb = np.asarray(channels["RGBA"].pixels)[..., :3]
            elif all(c in channels for c in "RGB"):
                rgb = np.stack([np.asarray(channels[c].pixels) for c in "RGB"], axis=-1)
            elif "Y" in channels:
                y = np.asarray(channels["Y"].pixels)
                rgb = np.stack([y, y, y], axis=-1)
            else:
                raise InputError(f"{path}: an EXR file without R, G, B or Y channels "
                                 f"(has {', '.join(channels)})")
    except InputError:
        raise
    except Exception as exc:  # the binding raises plain exceptions for corrupt files
        text = " ".join(str(exc).split())[:160] or type(exc).__name__
        raise InputError(f"{path}: not a readable OpenEXR file (truncated or corrupt: {text})"
                         ) from None
    return rgb.astype(np.float32)


def write_exr_file(path: str | os.PathLike, rgb: np.ndarray) -> None:
    """Write linear float RGB (H, W, 3) to `path` as .exr (float32, ZIP), directly: for a
    temporary that `atomic_write_all` hands out (write_hdr_image is the atomic one).

    Parameters
    ----------
    path : the file to write (its name need not end in .exr).
    rgb : (H, W, 3) linear RGB, written as float32.
    """
    import OpenEXR

    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    channels = {"RGB": np.ascontiguousarray(rgb, dtype=np.float32)}
    with OpenEXR.File(header, channels) as f:
        f.write(str(path))


# -- public --------------------------------------------------------------------------------

def read_hdr_image(path: str | os.PathLike, clamp_negative: bool = True) -> np.ndarray:
    """Read an .exr or .hdr (Radiance RGBE) file as linear float32 RGB, shape (H, W, 3).

    Lossy EXR compression leaves small negative values: they are clamped to 0 unless
    `clamp_negative` is False. NaN or infinite values are an error.

    An EXR needs R, G, B (or RGB/RGBA) or Y channels; a Y-only file is made grey RGB.

    Parameters
    ----------
    path : an .exr or .hdr file.
    clamp_negative : clamp negative values to 0.

    Returns
    -------
    (H, W, 3) float32 linear RGB.

    Raises
    ------
    InputError
        For a missing, unreadable, corrupt or too large file, another extension, a file whose
        content is not of its extension's type, or NaN or infinite values.
    """
    path = Path(path)
    check_readable(path)
    ext = path.suffix.lower()
    if ext == ".exr":
        rgb = _read_exr(path)
    elif ext == ".hdr":
        with open(path, "rb") as f:
            magic = f.read(2)
        if magic != b"#?":
            raise InputError(f"{path}: not a Radiance .hdr file (no '#?' header; a PNG or JPEG "
                             "named .hdr would be read as 0-255 radiance)")
        try:
            bgr = decode_image(path)
        except InputError as exc:
            raise InputError(str(exc).replace("not an image OpenCV can decode",
                                              "not a readable Radiance .hdr file")) from None
        if bgr.dtype != np.float32 or bgr.ndim != 3:
            raise InputError(f"{path}: not a Radiance .hdr file (decoded as {bgr.dtype})")
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    else:
        raise InputError(f"{path}: expected an .exr or .hdr environment map, got {ext or 'no extension'!r}")
    rgb = as_image(rgb, str(path))
    return np.maximum(rgb, 0.0) if clamp_negative else rgb


def write_hdr_image(path: str | os.PathLike, rgb: np.ndarray) -> Path:
    """Write linear float RGB (H, W, 3) to .exr (float32, ZIP) or .hdr (RGBE), atomically.

    Parameters
    ----------
    path : the file; its extension picks the format.
    rgb : (H, W, 3) linear RGB (grey (H, W) is made RGB), finite.

    Returns
    -------
    Path : `path`.

    Raises
    ------
    UsageError
        For another extension.
    InputError
        For an image of the wrong shape or with NaN or infinite values, or a failed write.
    """
    path = Path(path)
    rgb = np.ascontiguousarray(as_image(rgb, str(path), min_size=1))
    ext = path.suffix.lower()
    if ext == ".exr":
        return atomic_write(path, lambda tmp: write_exr_file(tmp, rgb))
    if ext == ".hdr":
        def write(tmp: str) -> None:
            if not cv2.imwrite(tmp, cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
                raise InputError(f"{path}: cannot be written (OpenCV could not write the .hdr "
                                 "file: a full disk?)")
        return atomic_write(path, write)
    raise UsageError(f"{path}: expected an .exr or .hdr file name, got {ext or 'no extension'!r}")


def write_png(path: str | os.PathLike, image: np.ndarray, exposure: float | None = None, *,
              atomic: bool = True) -> Path:
    """Write an RGB image as PNG. uint8 data is written as it is; float data is linear radiance,
    shown with `exposure` (1 if None) and the sRGB encoding. `atomic=False` writes `path`
    directly (it is already a temporary, as `atomic_write_all` hands out).

    Parameters
    ----------
    path : the .png file.
    image : (H, W, 3) RGB or (H, W) grey: uint8 codes, or float linear radiance.
    exposure : the scale of float data before encoding (None: 1).
    atomic : write through a temporary and rename.

    Returns
    -------
    Path : `path`.

    Raises
    ------
    InputError
        If OpenCV cannot write the file.
    """
    image = np.asarray(image)
    if image.dtype != np.uint8:
        image = to_preview(image, 1.0 if exposure is None else exposure)
    if image.ndim == 2:
        bgr = image
    else:
        bgr = cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2BGR)

    def write(tmp: str) -> None:
        if not cv2.imwrite(tmp, bgr):
            raise InputError(f"{path}: cannot be written (OpenCV could not write the PNG "
                             "file: a full disk?)")
    if not atomic:
        write(str(path))
        return Path(path)
    return atomic_write(path, write)


#: the deepest nesting a JSON input may have (camlight's own files are a few levels deep)
MAX_JSON_DEPTH = 64


def read_json(path: str | os.PathLike, what: str = "a JSON file", kind: type = dict):
    """A JSON input file, decoded and checked: the one reader of the JSON files a user hands
    camlight (a room's ROOM.json, a response curve, a training set's manifest).

    Parameters
    ----------
    path : the file.
    what : what the file should be, for the message ("a camlight room description").
    kind : the type its top-level value must have (dict: a JSON object; list: an array).

    Returns
    -------
    dict or list : the decoded value.

    Raises
    ------
    InputError
        One line naming `path`: missing or unreadable, not UTF-8, not JSON, nested more than
        MAX_JSON_DEPTH levels (also so deep that Python's own decoder would run out of
        stack), or of another top-level type (null, a string, a number).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: no such file ({what} was expected)") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a folder, not {what}") from None
    except UnicodeDecodeError:
        raise InputError(f"{path}: not UTF-8 text, not {what}") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    deep = InputError(f"{path}: not {what} (nested more than {MAX_JSON_DEPTH} levels deep)")
    try:
        value = json.loads(text)
    except RecursionError:
        raise deep from None
    except ValueError as exc:
        raise InputError(f"{path}: not {what} (invalid JSON: {exc})") from None
    if json_depth(value) > MAX_JSON_DEPTH:
        raise deep
    if not isinstance(value, kind):
        names = {dict: "a JSON object", list: "a JSON array"}
        raise InputError(f"{path}: not {what} (expected {names.get(kind, kind.__name__)}, got "
                         f"{_json_kind(value)})")
    return value


def _json_kind(value) -> str:
    if value is None:
        return "null"
    return {bool: "true/false", str: "a string", int: "a number", float: "a number",
            list: "an array", dict: "an object"}.get(type(value), type(value).__name__)


def json_depth(value) -> int:
    """How deeply a decoded JSON value nests, walked without recursion.

    Parameters
    ----------
    value : a decoded JSON value.

    Returns
    -------
    int : 0 for a scalar, 1 for a flat object or array, one more per level inside.

    Examples
    --------
    >>> json_depth(3), json_depth({"a": [1, {"b": 2}]})
    (0, 3)
    """
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, (dict, list)):
            deepest = max(deepest, level)
            for child in (item.values() if isinstance(item, dict) else item):
                if isinstance(child, (dict, list)):
                    stack.append((child, level + 1))
    return deepest


def write_json(path: str | os.PathLike, obj) -> Path:
    """Write `obj` as indented JSON, atomically.

    numpy arrays and scalars are written as lists and numbers.

    Parameters
    ----------
    path : the file.
    obj : JSON-ready data.

    Returns
    -------
    Path : `path`.

    Raises
    ------
    InputError
        If a value is NaN or infinite (JSON cannot hold them), or the write fails.
    """
    text = json_text(obj, path)
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text + "\n"))


def json_text(obj, path: str | os.PathLike = "JSON") -> str:
    """`obj` as indented JSON; a NaN or infinite number (which JSON cannot hold) is an
    `InputError` rather than an invalid file."""
    try:
        return json.dumps(obj, indent=2, default=_json_default, allow_nan=False)
    except ValueError:
        raise InputError(f"{path}: the values to write are NaN or infinite (an input or option "
                         "too large or not finite)") from None


def _json_default(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")


def decode_8bit(frame_uint8: np.ndarray) -> np.ndarray:
    """8-bit sRGB RGB -> linear float32 by table lookup."""
    return SRGB_DECODE_LUT[frame_uint8]


def read_frame(path: str | os.PathLike) -> np.ndarray:
    """Read a camera frame as linear float32 RGB (H, W, 3).

    8-bit and 16-bit images (PNG, JPEG, ...) are sRGB-encoded and decoded here; .exr and .hdr
    frames are already linear.

    Grey images are made RGB, an alpha channel is dropped, EXIF orientation is applied.

    Parameters
    ----------
    path : an image file.

    Returns
    -------
    (H, W, 3) float32 linear RGB, rows top first.

    Raises
    ------
    InputError
        For a missing, unreadable, corrupt or too large file, or an image of another depth.
    """
    path = Path(path)
    check_readable(path)
    ext = path.suffix.lower()
    if ext in HDR_EXTENSIONS:
        return read_hdr_image(path)
    # ANYDEPTH | ANYCOLOR keeps 16-bit and grey images as they are and, unlike UNCHANGED,
    # turns the picture as its EXIF orientation says (a phone's portrait photo stands upright)
    bgr = decode_image(path, cv2.IMREAD_ANYDEPTH | cv2.IMREAD_ANYCOLOR)
    if bgr.dtype not in (np.uint8, np.uint16):
        raise InputError(f"{path}: a {bgr.dtype} image; expected an 8- or 16-bit picture, or "
                         "an .exr/.hdr file for linear values")
    if bgr.ndim == 2:
        bgr = cv2.cvtColor(bgr, cv2.COLOR_GRAY2BGR)
    elif bgr.shape[2] == 4:
        bgr = cv2.cvtColor(bgr, cv2.COLOR_BGRA2BGR)
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    as_image(rgb, str(path))  # size check
    if rgb.dtype == np.uint8:
        return decode_8bit(rgb)
    if rgb.dtype == np.uint16:
        return srgb_to_linear(rgb.astype(np.float32) / 65535.0)
    return as_image(rgb, str(path))


# -- the package's data ----------------------------------------------------------------------

#: the shipped LightingPrior's file among the package data (how it was made: its README.md)
PRIOR_FILE = "lighting_prior.npz"
#: the demo panorama among the package data (CC0; `camlight demo`, ``sim:demo``)
DEMO_PANORAMA_FILE = "pmndrs_apartment.exr"


def content_digest(path: str | os.PathLike) -> str:
    """SHA-256 (hex) of a file's content, read in 1 MiB blocks.

    Parameters
    ----------
    path : the file.

    Returns
    -------
    str : 64 hex digits.

    Raises
    ------
    InputError
        If the file cannot be read.
    """
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    return h.hexdigest()


def data_file(name: str) -> "Traversable":
    """A file of the package's data folder, camlight/data (what each is: its README.md): the
    one place the package data is looked up.

    Parameters
    ----------
    name : the file's name, e.g. ``pmndrs_apartment.exr``.

    Returns
    -------
    importlib.resources.abc.Traversable : the file (a Path in a source tree or an unpacked
        install; `importlib.resources.as_file` gives a real path in every case).
    """
    return resources.files("camlight") / "data" / name


# -- CAMERA.json: a calibrated camera ------------------------------------------------------------

#: the "format" marker and the version of CAMERA.json this camlight writes (and the newest it
#: reads)
CAMERA_FORMAT = "camlight-camera"
CAMERA_VERSION = 1
#: a CAMERA.json is a few hundred bytes; anything far larger is not one
_CAMERA_MAX_BYTES = 1 << 20


def camera_document(camera: Camera, *, rms_px: float | None = None,
                    source: str | None = None, **extra) -> dict:
    """The CAMERA.json document of `camera` (docs/camera.md): JSON-ready.

    Parameters
    ----------
    camera : the camera (its orientation and widening are not part of a calibration and are
        not written).
    rms_px : the calibration's RMS reprojection error in pixels, or None (not measured).
    source : what produced it ("calibrate-camera", "self-calibration", ...), or None.
    **extra : further JSON-ready fields kept in the file (views used, board, ...).

    Returns
    -------
    dict : format, version, model, width, height, fx, fy, cx, cy, camera_matrix (OpenCV's K),
        distortion and distortion_names (OpenCV's order), mirrored, fov_x_deg and fov_y_deg
        (the undistorted model's apertures: what ``--fov`` would take), fov_seen_deg (x, y,
        diagonal: the angles the frame spans through the distortion), rms_reprojection_px,
        source, and `extra`.
    """
    seen = [math.degrees(a) for a in camera.apertures_seen()]
    doc = {
        "format": CAMERA_FORMAT, "version": CAMERA_VERSION,
        "model": camera.model, "width": camera.width, "height": camera.height,
        "fx": camera.fx, "fy": camera.fy, "cx": camera.cx, "cy": camera.cy,
        "camera_matrix": camera.intrinsic_matrix.tolist(),
        "distortion": list(camera.distortion_coefficients),
        "distortion_names": list(camera.lens.coeff_names),
        "mirrored": bool(camera.mirrored),
        "fov_x_deg": math.degrees(camera.fov_x_eff), "fov_y_deg": math.degrees(camera.fov_y_eff),
        "fov_seen_deg": {"x": seen[0], "y": seen[1], "diagonal": seen[2]},
        "rms_reprojection_px": None if rms_px is None else float(rms_px),
        "source": source,
    }
    doc.update(extra)
    return doc


def write_camera(path: str | os.PathLike, camera: Camera, **fields) -> Path:
    """Write `camera` as CAMERA.json, atomically (`camera_document`'s fields).

    Parameters
    ----------
    path : the file.
    camera : the camera.
    **fields : `camera_document`'s keywords (rms_px, source, extras).

    Returns
    -------
    Path : `path`.

    Raises
    ------
    InputError
        If the write fails (the file is then as it was).
    """
    return write_json(path, camera_document(camera, **fields))


def read_camera(path: str | os.PathLike) -> Camera:
    """The camera of a CAMERA.json file (`write_camera`, `camlight calibrate-camera`).

    Parameters
    ----------
    path : the file.

    Returns
    -------
    Camera : at the home pose, with the file's model, size, intrinsics, distortion and feed.

    Raises
    ------
    InputError
        For a missing, unreadable, corrupt, too deeply nested or oversized file, one of
        another kind or a newer version, or impossible values, each in one line naming it.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such camera file")
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if size > _CAMERA_MAX_BYTES:
        raise InputError(f"{path}: not a CAMERA.json ({size} bytes; one is a few hundred)")
    data = read_json(path, "a camlight CAMERA.json")  # a JSON object, not nested deeply
    if data.get("format") != CAMERA_FORMAT:
        raise InputError(f"{path}: not a camlight CAMERA.json (expected format "
                         f"{CAMERA_FORMAT!r}, got {data.get('format')!r}; make one with "
                         "camlight calibrate-camera or camlight capture --write-camera)")
    version = data.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise InputError(f"{path}: CAMERA.json version must be a whole number >= 1, got "
                         f"{version!r}")
    if version > CAMERA_VERSION:
        raise InputError(f"{path}: CAMERA.json version {version} is newer than this camlight "
                         f"reads ({CAMERA_VERSION}): upgrade camlight")

    def number(key: str) -> float:
        value = data.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(value):
            raise InputError(f"{path}: {key} must be a finite number, got {value!r}")
        return float(value)

    for key in ("width", "height"):
        value = data.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 2:
            raise InputError(f"{path}: {key} must be a whole number of pixels >= 2, got "
                             f"{value!r}")
    coeffs = data.get("distortion", [])
    if not isinstance(coeffs, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in coeffs):
        raise InputError(f"{path}: distortion must be a list of numbers, got {coeffs!r}")
    model = data.get("model")
    if not isinstance(model, str):
        raise InputError(f"{path}: model must be a camera model's name, got {model!r}")
    fx, fy, cx, cy = (number(key) for key in ("fx", "fy", "cx", "cy"))
    try:
        return Camera.from_intrinsics(data["width"], data["height"], fx, fy, cx, cy, model=model,
                                      distortion=tuple(coeffs),
                                      mirrored=bool(data.get("mirrored", False)))
    except CamlightError as exc:
        raise InputError(f"{path}: {exc}") from None
