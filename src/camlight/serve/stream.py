"""The WebSocket of `camlight serve` (WS /ws): one client's messages read (the browser's JPEG
frames, subscriptions, settings) and, beside them, the estimates and what it subscribed to
(binary maps, the camera preview) sent at its rate. Privacy: camlight.serve.app's docstring.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import time

from ..errors import CamlightError
from .hub import Hub
from .maps import _cached_maps
from .messages import MAX_MESSAGE_BYTES, parse_message, parse_settings, parse_subscription

__all__ = ["ws_endpoint"]


async def ws_endpoint(websocket):
    """One client: its messages read here (frames, subscriptions, settings), the estimates
    and what it subscribed to sent by `_send_loop` beside it.

    Parameters
    ----------
    websocket : starlette.websockets.WebSocket, past the `Guard` (Host, Origin, token).
    """
    from starlette.websockets import WebSocketDisconnect

    # the Guard has checked the Host, the Origin (if any) and the token; a page's
    # settings need an Origin (browsers always send one): a client without one may watch
    browser_page = websocket.headers.get("origin") is not None
    app_state = websocket.app.state
    hub = app_state.hub
    await websocket.accept()
    state = {"rate": None, "maps": None, "preview": None}
    event = hub.waiter()
    event.set()
    sender = asyncio.create_task(_send_loop(websocket, event, state))
    try:
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                break
            if message.get("bytes") is not None:
                reason = _frame(app_state.browser_source, message["bytes"])
            else:
                reason = await _control(hub, message.get("text") or "", state, event,
                                        browser_page)
            if reason:
                await websocket.close(code=1003 if reason.startswith("binary") else 1008,
                                      reason=reason[:120])
                break
    except WebSocketDisconnect:
        pass
    finally:
        sender.cancel()
        with contextlib.suppress(BaseException):
            await sender
        hub.drop(event)
        if state.get("preview") is not None:
            hub.want_preview(False)


def _frame(browser_source, data: bytes) -> str | None:
    if browser_source is None:
        return "binary frames: this server's source is not the browser's camera"
    if len(data) > MAX_MESSAGE_BYTES:
        return "binary frame too large"
    try:
        browser_source.push_jpeg(data)
    except CamlightError as exc:
        return f"binary frame: {exc}"
    return None


async def _control(hub: Hub, text: str, state: dict, event, browser_page: bool) -> str | None:
    try:
        message = parse_message(text)
    except ValueError as exc:
        return str(exc)
    if message["type"] == "settings":
        if not browser_page:
            return ("settings need an Origin header naming an allowed page (a settings "
                    "change is a state change)")
        try:
            fields = parse_settings(message)
        except ValueError as exc:
            return str(exc)
        return await asyncio.to_thread(_settings, hub, fields)  # builds a pipeline: off the loop
    try:
        sub = parse_subscription(message)
    except ValueError as exc:
        return f"bad subscribe: {exc}"
    was, now = state.get("preview") is not None, sub["preview"] is not None
    if now != was:
        hub.want_preview(now)
    state.update(sub)
    event.set()
    return None


def _settings(hub: Hub, fields: dict) -> str | None:
    smooth, mode, room = (fields["smoothing_half_life_s"], fields["extrapolation"],
                          fields["room"])
    weight, constant = fields["added_weight"], fields["added_constant"]
    try:
        if weight is not None or constant is not None:
            hub.set_added(weight, constant)
        if mode is not None or smooth is not None or room is not None:
            hub.reconfigure(mode, None if smooth is None else float(smooth), room)
    except CamlightError as exc:
        return f"bad settings: {exc}"
    return None


async def _send_loop(websocket, event, state):
    app_state = websocket.app.state
    seen = 0
    while True:
        await event.wait()
        event.clear()
        snap = app_state.hub.snapshot()
        if snap.record is None or snap.version == seen:
            continue
        seen = snap.version
        started = time.perf_counter()
        await websocket.send_text(json.dumps({**snap.record, "sent_at": time.time()},
                                             separators=(",", ":")))
        await _send_maps(websocket, app_state, snap, state.get("maps") or ())
        await _send_preview(websocket, app_state.hub, snap, state)
        rate = state.get("rate")
        if rate:
            wait = 1.0 / rate - (time.perf_counter() - started)
            if wait > 0:
                await asyncio.sleep(wait)


async def _send_maps(websocket, app_state, snap, subscriptions) -> None:
    for sub in subscriptions:
        header, blob = await _cached_maps(app_state, snap, sub["map"], sub["layout"],
                                          sub["size"], sub["engine"])
        header = {**header, "frame": snap.record.get("frame")}
        await websocket.send_text(json.dumps(header))
        await websocket.send_bytes(blob)


async def _send_preview(websocket, hub: Hub, snap, state: dict) -> None:
    preview = state.get("preview")
    if preview is None:  # only for a client that asked (privacy: module docstring)
        return
    for header, blob in await asyncio.to_thread(hub.preview, snap, preview["width"]):
        if state.get("preview") is None:  # it stopped asking meanwhile
            break
        hub.preview_sent += 1  # counted where it is decided, on the event loop
        await websocket.send_text(json.dumps(header))
        await websocket.send_bytes(blob)
