"""JSON in and out: reading with the depth and kind checked, writing atomically, NumPy
scalars and arrays made plain, NaN refused.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..errors import InputError
from .atomic import atomic_write

__all__ = [
    "json_depth",
    "read_json",
    "write_json",
]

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
