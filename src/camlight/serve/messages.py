"""What a `camlight serve` client may say (docs/serve.md): its WebSocket messages decoded and
checked (subscriptions, settings) and the limits on what it may ask for (MAX_MAP_SIZES,
MAX_MAPS, MAX_MESSAGE_BYTES, MAX_MESSAGE_DEPTH); each check raises ValueError with the reason.
"""

from __future__ import annotations

import json
import math

from .. import engines
from ..io import json_depth
from .hub import MAX_PREVIEW_WIDTH

__all__ = ["MAX_MAPS", "MAX_MAP_SIZES", "MAX_MESSAGE_BYTES", "MAX_MESSAGE_DEPTH",
           "check_layout", "check_map_size", "parse_message", "parse_settings",
           "parse_subscription"]

#: largest map side a client may ask for over the WebSocket or /maps, per layout: each costs
#: at most about 40 ms of one core, a few estimates' worth (a cube of 6 x 128 x 128 faces
#: ~35 ms, a 512 x 256 lat-long ~30 ms, a 64 x 64 angular map resampled ~37 ms; docs/serve.md)
MAX_MAP_SIZES = {"cube": 128, "latlong": 256, "angular": 64}
#: largest WebSocket message a client may send (a JPEG frame)
MAX_MESSAGE_BYTES = 4 << 20
#: deepest nesting of a client's JSON message (a subscription is three levels deep)
MAX_MESSAGE_DEPTH = 8
#: most maps one subscription may ask for with each estimate
MAX_MAPS = 4


def _bad(reason: str) -> ValueError:
    return ValueError(reason)


#: the export format that stands behind each streamed layout
_LAYOUT_FORMATS = {"cube": "cube-faces", "latlong": "latlong"}


def check_layout(engine: engines.EnginePreset, layout: str) -> None:
    """Raise ValueError unless `engine` has a verified loader for `layout` ("angular" is
    camlight's own map and always allowed).

    Parameters
    ----------
    engine : the engine preset.
    layout : "cube", "latlong" or "angular" (other names pass: the caller checks them).

    Raises
    ------
    ValueError
        Naming the layouts `engine` takes.
    """
    fmt = _LAYOUT_FORMATS.get(layout)
    if fmt is not None and fmt not in engine.formats:
        takes = [k for k, v in _LAYOUT_FORMATS.items() if v in engine.formats] + ["angular"]
        raise _bad(f"maps.layout {layout}: not verified for {engine.name}; "
                   f"{engine.name} takes {', '.join(takes)}")


def check_map_size(layout: str, size, name: str = "size") -> None:
    """Raise ValueError unless `size` is a whole number 1..MAX_MAP_SIZES[layout] (the cap that
    keeps one map request to a fraction of a second of CPU).

    Parameters
    ----------
    layout : "cube", "latlong" or "angular".
    size : the requested side (any JSON value).
    name : what the message calls it.

    Raises
    ------
    ValueError
        Naming the layout's largest size.

    Examples
    --------
    >>> check_map_size("cube", 16)
    >>> check_map_size("angular", 512)
    Traceback (most recent call last):
    ...
    ValueError: size: expected a whole number 1..64 for the angular layout
    """
    top = MAX_MAP_SIZES[layout]
    if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= top:
        raise _bad(f"{name}: expected a whole number 1..{top} for the {layout} layout")


def _parse_map_request(maps) -> dict:
    if not isinstance(maps, dict):
        raise _bad("maps: expected an object {map, layout, size, for} or a list of them")
    which = maps.get("map", "diffuse")
    layout = maps.get("layout", "cube")
    size = maps.get("size", 16)
    engine = maps.get("for", "three")
    if not isinstance(which, str) or which not in ("diffuse", "glossy"):
        raise _bad("maps.map: expected diffuse or glossy")
    if not isinstance(layout, str) or layout not in MAX_MAP_SIZES:
        raise _bad("maps.layout: expected cube, latlong or angular")
    check_map_size(layout, size, "maps.size")
    if not isinstance(engine, str) or engine not in engines.ENGINES:
        raise _bad(f"maps.for: expected one of {', '.join(engines.ENGINES)}")
    check_layout(engines.get_engine(engine), layout)
    return {"map": which, "layout": layout, "size": size, "engine": engines.get_engine(engine)}


def parse_subscription(message: dict) -> dict:
    """Check a client's {"type": "subscribe", ...}; raise ValueError with the reason.

    Fields (each optional; a subscription replaces the previous one):
    rate : estimates per second, at most.
    maps : {map, layout, size, for} or a list of up to MAX_MAPS of them: binary maps after
        each estimate.
    preview : {"width": W} (8..MAX_PREVIEW_WIDTH): the camera frame, W wide, and the frame on
        the virtual mirror ball, W x W, as JPEG after each estimate; null or absent: none.

    Parameters
    ----------
    message : the client's JSON message, decoded.

    Returns
    -------
    dict : {"rate": float or None, "maps": list of {map, layout, size, engine (a preset)} or
        None, "preview": {"width": W} or None}.

    Raises
    ------
    ValueError
        Naming the field that is wrong and what it expects.

    Examples
    --------
    >>> parse_subscription({"type": "subscribe", "rate": 10, "preview": {"width": 64}})
    {'rate': 10.0, 'maps': None, 'preview': {'width': 64}}
    """
    out = {"rate": None, "maps": None, "preview": None}
    rate = message.get("rate")
    if rate is not None:
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) \
                or not math.isfinite(rate) or not 0 < rate <= 240:
            raise _bad("rate: expected estimates per second in (0, 240]")
        out["rate"] = float(rate)
    maps = message.get("maps")
    if maps is not None:
        if isinstance(maps, list):
            if not 1 <= len(maps) <= MAX_MAPS:
                raise _bad(f"maps: expected 1..{MAX_MAPS} map requests")
            out["maps"] = [_parse_map_request(m) for m in maps]
        else:
            out["maps"] = [_parse_map_request(maps)]
    out["preview"] = _parse_preview(message.get("preview"))
    return out


def _parse_preview(preview) -> dict | None:
    """A subscription's preview field checked: {"width": W} or None."""
    if preview is None or preview is False:
        return None
    width = preview.get("width", 160) if isinstance(preview, dict) else None
    if isinstance(width, bool) or not isinstance(width, int) \
            or not 8 <= width <= MAX_PREVIEW_WIDTH:
        raise _bad(f"preview: expected {{\"width\": W}}, W a whole number "
                   f"8..{MAX_PREVIEW_WIDTH}")
    return {"width": width}


def parse_message(text: str) -> dict:
    """A client's text message decoded and checked: a JSON object of type "subscribe" or
    "settings", at most MAX_MESSAGE_DEPTH deep; raise ValueError with the reason otherwise.

    Parameters
    ----------
    text : the message as received.

    Returns
    -------
    dict : the decoded message (its fields are checked by `parse_subscription` or
        `parse_settings`).

    Raises
    ------
    ValueError
        For text that is not JSON, nests too deeply (also one that would exhaust Python's
        recursion), or is not such an object.

    Examples
    --------
    >>> parse_message('{"type": "subscribe", "rate": 5}')
    {'type': 'subscribe', 'rate': 5}
    >>> parse_message("[" * 100000)
    Traceback (most recent call last):
    ...
    ValueError: malformed message: nested too deeply (at most 8 levels)
    """
    deep = ValueError(f"malformed message: nested too deeply (at most {MAX_MESSAGE_DEPTH} "
                      "levels)")
    try:
        message = json.loads(text)
    except RecursionError:
        raise deep from None
    except ValueError:
        raise ValueError("malformed message: expected JSON") from None
    if json_depth(message) > MAX_MESSAGE_DEPTH:
        raise deep
    if not isinstance(message, dict) or message.get("type") not in ("subscribe", "settings"):
        raise ValueError("unknown message: expected {\"type\": \"subscribe\" or "
                         "\"settings\", ...}")
    return message


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def parse_settings(message: dict) -> dict:
    """Check the types of a client's {"type": "settings", ...} (the hub checks the ranges);
    raise ValueError with the reason.

    Fields (each optional): extrapolation (a mode name), smoothing_half_life_s (seconds),
    room (true or false), added_weight (a number), added_constant ([r, g, b] numbers).

    Parameters
    ----------
    message : the decoded message.

    Returns
    -------
    dict : {"extrapolation", "smoothing_half_life_s", "room", "added_weight",
        "added_constant"}, None for each field not given.

    Raises
    ------
    ValueError
        Naming the field that is wrong.

    Examples
    --------
    >>> parse_settings({"type": "settings", "room": False})["room"]
    False
    """
    out = {name: message.get(name) for name in ("extrapolation", "smoothing_half_life_s",
                                                "room", "added_weight", "added_constant")}
    if out["smoothing_half_life_s"] is not None and not _number(out["smoothing_half_life_s"]):
        raise _bad("bad settings: smoothing_half_life_s: expected seconds")
    if out["extrapolation"] is not None and not isinstance(out["extrapolation"], str):
        raise _bad("bad settings: extrapolation: expected a mode name")
    if out["room"] is not None and not isinstance(out["room"], bool):
        raise _bad("bad settings: room: expected true or false")
    if out["added_weight"] is not None and not _number(out["added_weight"]):
        raise _bad("bad settings: added_weight: expected a weight in [0, 1000]")
    constant = out["added_constant"]
    if constant is not None and not (isinstance(constant, list) and len(constant) == 3
                                     and all(_number(c) for c in constant)):
        raise _bad("bad settings: added_constant: expected [r, g, b] radiance in [0, 1000]")
    return out
