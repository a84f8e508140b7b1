"""The live pipeline behind `camlight serve`: one thread runs `camlight.live.run_live`, and the
newest estimate is kept in one slot that every client reads (docs/serve.md).

Nothing queues: a client that is slow, or never reads, is handed the newest estimate whenever
it is ready for one, and the estimates it missed are simply gone.
"""

from __future__ import annotations

import asyncio
import io
import math
import threading
from dataclasses import dataclass, replace

import cv2
import numpy as np

from ..colour import to_preview
from ..combine import combine_maps, filtered_maps
from ..envmap import EnvMap
from ..errors import InputError, UsageError
from ..engines import rim_extended
from ..extrapolation import Extrapolation, parse_extrapolation
from ..live import LiveOptions, run_live
from ..pipeline import Pipeline
from ..sh import sh_project_envmap
from ..sources import BrowserSource, Frame, Source  # BrowserSource re-exported: serve.hub's
from ..threads import one_thread_per_call

__all__ = ["BrowserSource", "Hub", "Snapshot", "preview_images"]

#: the largest preview width a client may ask for (the frame; the mirror ball is W x W)
MAX_PREVIEW_WIDTH = 640


@dataclass(frozen=True)
class Snapshot:
    """The newest estimate: its JSON record (smoothed, as `camlight live --jsonl` prints it),
    the estimate itself (its maps unsmoothed), its camera frame (linear RGB, only while a
    client has asked for the preview; else None: frames are not kept), and a counter that
    grows by one per estimate.

    Attributes
    ----------
    record : the JSON record, or None before the first estimate.
    estimate : the camlight.pipeline.Estimate (maps unsmoothed), or None.
    frame_linear : (H, W, 3) float32 linear RGB camera frame, or None.
    version : 0 before the first estimate, then 1, 2, ...
    """

    record: dict | None
    estimate: object | None
    frame_linear: np.ndarray | None
    version: int


def _inner(name: str) -> property:
    """A read-only attribute of the tapped source (`_FrameTap._source`)."""
    return property(lambda self: getattr(self._source, name))


class _FrameTap(Source):
    """The hub's source as the live loop sees it: reads pass through, and while a client asks
    for the preview the newest few frames are kept in memory (never written), so that each
    estimate can be paired with the frame it was made from. `close` is left to the hub: the
    live loop is restarted on the same source when the settings change.

    Each restart (`restart`) counts the frames' times from 0 again: the live loop paces files
    and the simulation by a frame's time since the loop started, so a restarted loop would
    otherwise wait as long as the source had already run."""

    def __init__(self, source: Source, wanted):
        self._source = source
        self._wanted = wanted
        self._lock = threading.Lock()
        self._frames: dict[int, np.ndarray] = {}
        self._time_offset_s: float | None = None

    def restart(self) -> None:
        """The next frame read starts the clock again (time 0)."""
        self._time_offset_s = None

    def __getattr__(self, name):
        return getattr(self._source, name)

    # what the source is and declares (sources.Source) is its own: Source's class attributes
    # would otherwise hide it from __getattr__
    kind = _inner("kind")
    finite = _inner("finite")
    lossless = _inner("lossless")
    recorded = _inner("recorded")
    realtime_default = _inner("realtime_default")
    nominal_fps = _inner("nominal_fps")

    def read(self) -> Frame | None:
        frame = self._source.read()
        if frame is not None:
            if self._time_offset_s is None:
                self._time_offset_s = frame.time_s
            frame = replace(frame, time_s=frame.time_s - self._time_offset_s)
        with self._lock:
            if frame is not None and self._wanted():
                self._frames[frame.index] = frame.linear
                for old in sorted(self._frames)[:-4]:  # the capture thread reads ahead
                    del self._frames[old]
            elif self._frames and not self._wanted():
                self._frames.clear()
        return frame

    def take(self, index: int) -> np.ndarray | None:
        """The frame of this index if it is kept (and the preview still wanted), else None."""
        with self._lock:
            if not self._wanted():
                self._frames.clear()
                return None
            return self._frames.get(index)

    def clear(self) -> None:
        with self._lock:
            self._frames.clear()

    @property
    def kept(self) -> int:
        """How many frames are held in memory now (0 unless a client asks for the preview)."""
        with self._lock:
            return len(self._frames)

    def set_exposure_ev(self, ev: float) -> bool:
        return self._source.set_exposure_ev(ev)

    def hold_white_balance(self) -> bool | None:
        return self._source.hold_white_balance()

    def describe(self) -> str:
        return self._source.describe()

    def close(self) -> None:  # the hub closes the source itself (Hub.stop)
        pass


class Hub:
    """Runs the live loop on a thread and keeps the newest estimate for the clients.

    Parameters
    ----------
    source, pipeline : as `camlight.live.run_live` takes them.
    smooth_half_life_s : the live loop's smoothing half-life.
    decorate : called with each record (dict) before it is published; returns the record to
        publish (the server adds its engine's SH form there).
    room : the captured room (camlight.room.RoomMap) the studio may switch on and off; None
        when the server has none (or the pipeline's, when its fill is the room's). The room is
        switched on as every room is chosen: the spec ``Extrapolation("room", {"room": room})``.
    added_maps : fixed maps (camlight.EnvMap) added to every estimate, as `camlight live
        --add-map` does (`combine.live_addition`).
    added_weights, added_yaws_rad : one weight and one yaw (radians) per added map (default
        1 and 0 each).
    extrapolation : the mode the studio shows and returns to when the room is switched off
        (`camlight.extrapolation.Extrapolation`); None: the pipeline's own, or the default
        mode where the pipeline starts from the room.

    Camera frames: the newest frame is kept in memory only while some client asks for the
    preview (`want_preview`); otherwise no frame outlives its estimate.
    """

    def __init__(self, source: Source, pipeline, smooth_half_life_s: float = 0.1,
                 decorate=None, room=None, added_maps=(), added_weights=None,
                 added_yaws_rad=None, extrapolation: Extrapolation | None = None):
        self.source = source
        self.pipeline = pipeline
        self.smooth_half_life_s = smooth_half_life_s
        self.decorate = decorate or (lambda record: record)
        self.frames = 0
        self.error: str | None = None
        self.finished = threading.Event()
        self._lock = threading.Lock()
        self._snapshot = Snapshot(None, None, None, 0)
        self._pending = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._waiters: set[asyncio.Event] = set()
        self._thread: threading.Thread | None = None
        self._stop = False
        self._next = None
        started = _room_of(pipeline)
        self.room = room if room is not None else started
        #: the mode the studio shows (its ``extrapolation``), and the fill when the room is off
        self.mode = extrapolation if extrapolation is not None else \
            pipeline.settings.extrapolation if started is None else Extrapolation()
        self._preview_clients = 0
        self._tap = _FrameTap(source, lambda: self._preview_clients > 0)
        #: preview images sent to clients (frame and mirror ball each count one)
        self.preview_sent = 0
        self._preview_cache: tuple | None = None
        self.added_maps = tuple(added_maps)
        self._added_weights = list(added_weights) if added_weights is not None \
            else [1.0] * len(self.added_maps)
        self._added_yaws = list(added_yaws_rad) if added_yaws_rad is not None \
            else [0.0] * len(self.added_maps)
        self.added = {"weight": 1.0 if self.added_maps else 0.0, "constant": [0.0, 0.0, 0.0]}
        self._parts = None
        self._addition = None
        if self.added_maps:
            self._addition = self._make_addition(self.added)

    # -- the live thread ----------------------------------------------------------------
    def start(self, loop: asyncio.AbstractEventLoop) -> None:
        """Start the live loop's thread; `loop` is the event loop whose waiters it wakes.

        Parameters
        ----------
        loop : the server's asyncio event loop.
        """
        self._loop = loop
        self._thread = threading.Thread(target=self._run, name="camlight-serve-live",
                                        daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 10.0) -> None:
        """End the live loop (at its next frame), wait for its thread, close the source.

        Parameters
        ----------
        timeout : the longest wait for the thread, seconds (the source is closed only if it
            ended).
        """
        self._stop = True
        if isinstance(self.source, BrowserSource):
            self.source.close()
        if self._thread is not None:
            self._thread.join(timeout)
        if self._thread is None or not self._thread.is_alive():
            self.source.close()
        self._tap.clear()

    # -- the camera preview (only while a client asks) -------------------------------------
    def want_preview(self, on: bool) -> None:
        """A client starts (True) or stops (False) asking for the camera preview.

        When the last client stops, every kept frame is dropped at once.

        Parameters
        ----------
        on : True when a client starts asking, False when it stops.
        """
        with self._lock:
            self._preview_clients = max(0, self._preview_clients + (1 if on else -1))
            if self._preview_clients == 0:  # nobody asks: no frame is held, not even the last
                self._preview_cache = None
                self._snapshot = replace(self._snapshot, frame_linear=None)
        if not on:
            self._tap.take(-1)  # drops the kept frames when nobody asks any more

    @property
    def preview_clients(self) -> int:
        """How many clients ask for the camera preview now."""
        return self._preview_clients

    @property
    def frames_kept(self) -> int:
        """Camera frames held in memory now: 0 unless a client asks for the preview."""
        return self._tap.kept + (self.snapshot().frame_linear is not None)

    def preview(self, snap: Snapshot, width: int) -> list[tuple[dict, bytes]]:
        """The preview images of a snapshot (its frame, `width` wide, and its mirror ball,
        width x width) as (header, JPEG bytes); [] when the snapshot holds no frame. Made once
        per estimate and width, whichever client asks first.

        Parameters
        ----------
        snap : the snapshot.
        width : the frame preview's width in pixels.

        Returns
        -------
        list of (dict, bytes) : ({"type": "preview", "image": "frame" or "mirror_ball",
            "format": "jpeg", "frame", "width", "height"}, the JPEG).
        """
        if snap.frame_linear is None:
            return []
        key = (snap.version, width)
        cached = self._preview_cache
        if cached is not None and cached[0] == key:
            return cached[1]
        images = preview_images(snap.frame_linear, self.pipeline, width)
        frame = snap.record.get("frame") if snap.record else None
        out = [({"type": "preview", "image": name, "format": "jpeg", "frame": frame,
                 "width": int(img.shape[1]), "height": int(img.shape[0])}, data)
               for name, img, data in images]
        with self._lock:
            if self._preview_clients > 0:
                self._preview_cache = (key, out)
        return out

    def reconfigure(self, extrapolation: str | None = None,
                    smooth_half_life_s: float | None = None, room: bool | None = None) -> None:
        """Change the extrapolation mode (camlight.extrapolation's names, e.g. "border" or
        "constant:0.2,0.2,0.2"), the smoothing half-life and/or whether the room map fills the
        unseen directions (`room`, only when the hub has one). The live loop is restarted
        with them at its next frame (a new mode rebuilds the per-camera operator: a second or
        two).

        Parameters
        ----------
        extrapolation : the new mode's name, or None to keep it.
        smooth_half_life_s : the new half-life in seconds (>= 0), or None to keep it.
        room : True to fill from the hub's room map, False to stop, None to keep it.

        Raises
        ------
        UsageError
            For an unknown mode, a negative or non-finite half-life, or `room` True without a
            room map.
        """
        pipeline = self.pipeline
        mode = self.mode if extrapolation is None else parse_extrapolation(extrapolation)
        room_on = was_on = _room_of(pipeline) is not None
        if room is not None:
            if room and self.room is None:
                raise UsageError("room: this server has no room map (camlight serve --room "
                                 "ROOM.exr)")
            room_on = room
        if smooth_half_life_s is not None:
            if not (math.isfinite(smooth_half_life_s) and smooth_half_life_s >= 0):
                raise UsageError(f"smoothing: expected a half-life >= 0 s, got "
                                 f"{smooth_half_life_s}")
        if mode != self.mode or room_on != was_on:  # built here, not in the live loop
            spec = Extrapolation("room", {"room": self.room}) if room_on else mode
            pipeline = Pipeline(pipeline.camera, replace(pipeline.settings, extrapolation=spec))
        with self._lock:
            self._next = (pipeline, smooth_half_life_s, mode)

    def _run(self) -> None:
        try:
            with one_thread_per_call():  # the live loop's small calls, as `camlight live`
                self._run_loops()
        except Exception as exc:  # noqa: BLE001 - reported on /healthz, the server stays up
            self.error = str(exc) or type(exc).__name__
        finally:
            self.finished.set()
            self._wake()

    def _run_loops(self) -> None:
        """run_live until the hub stops; a settings change restarts it with the new pipeline."""
        while not self._stop:
            self._tap.restart()
            run_live(self._tap, self.pipeline,
                     LiveOptions(smooth_half_life_s=self.smooth_half_life_s, quiet=True,
                                 realtime=True),
                     hook=self._hook, on_record=self._on_record, stdout=io.StringIO())
            with self._lock:
                change, self._next = self._next, None
                if change is not None:  # the pipeline and the mode shown change together
                    self.pipeline, smooth, self.mode = change
            if change is None:
                break
            if smooth is not None:
                self.smooth_half_life_s = smooth

    def _hook(self, estimate):
        if self._stop or self._next is not None:  # ends run_live as Ctrl-C does
            raise KeyboardInterrupt
        addition = self._addition
        if addition is not None:
            estimate = addition(estimate)
        self._pending = estimate
        return estimate

    # -- maps added to the estimate (lighting design) -------------------------------------
    def _added_parts(self):
        """The --add-map maps (with their command-line weights and yaws) filtered once:
        (diffuse, glossy, SH), as `combine.live_addition` makes them. Filtering is linear, so
        the studio's weight scales these."""
        if self._parts is None:
            s = self.pipeline.settings
            fixed = combine_maps(self.added_maps, self._added_weights, self._added_yaws,
                                 "latlong", 128)
            diffuse, glossy = filtered_maps(fixed, s.output_size, s.glossy_exponent)
            self._parts = (diffuse.astype(np.float32), glossy.astype(np.float32),
                           sh_project_envmap(fixed))
        return self._parts

    def _make_addition(self, added: dict):
        """The hook adding the --add-map maps times `weight` and a constant map of radiance
        `constant` (RGB) to an estimate, or None when nothing is added. A constant L0 filters
        to L0 in both maps (the lobes are normalized) and has the SH L00 = 2 sqrt(pi) L0, the
        rest 0 (the white furnace, docs/filtering.md)."""
        weight = float(added["weight"]) if self.added_maps else 0.0
        rgb = np.asarray(added["constant"], np.float32)
        if weight == 0 and not rgb.any():
            return None
        n = self.pipeline.settings.output_size
        diffuse = np.broadcast_to(rgb, (n, n, 3)).astype(np.float32)
        glossy = diffuse.copy()
        sh = np.zeros((9, 3))
        sh[0] = 2.0 * math.sqrt(math.pi) * rgb
        if weight:
            d, g, c = self._added_parts()
            diffuse = diffuse + np.float32(weight) * d
            glossy = glossy + np.float32(weight) * g
            sh = sh + weight * np.asarray(c, np.float64)

        def add(estimate):
            return replace(estimate, diffuse=estimate.diffuse + diffuse,
                           glossy=estimate.glossy + glossy,
                           sh_radiance=estimate.sh_radiance + sh, sh_irradiance=None)
        return add

    def set_added(self, weight: float | None = None, constant=None) -> None:
        """Scale the --add-map maps by `weight` (0: off) and/or add a constant map of linear
        RGB radiance `constant` (0, 0, 0: none) to every estimate from the next frame on.

        Parameters
        ----------
        weight : the added maps' weight in [0, 1000], or None to keep it.
        constant : [r, g, b] linear radiance, each in [0, 1000], or None to keep it.

        Raises
        ------
        UsageError
            For a value out of range, or a positive weight without added maps.
        """
        added = dict(self.added)
        if weight is not None:
            if not (isinstance(weight, (int, float)) and math.isfinite(weight)
                    and 0 <= weight <= 1e3):
                raise UsageError("added_weight: expected a weight in [0, 1000]")
            if weight > 0 and not self.added_maps:
                raise UsageError("added_weight: this server has no added maps (camlight serve "
                                 "--add-map MAP)")
            added["weight"] = float(weight)
        if constant is not None:
            if not (isinstance(constant, (list, tuple)) and len(constant) == 3
                    and all(isinstance(c, (int, float)) and math.isfinite(c) and 0 <= c <= 1e3
                            for c in constant)):
                raise UsageError("added_constant: expected [r, g, b] radiance in [0, 1000]")
            added["constant"] = [float(c) for c in constant]
        addition = self._make_addition(added)  # filtered once, off the live loop
        self.added, self._addition = added, addition

    @property
    def settings_record(self) -> dict:
        """The live settings the studio shows (mode, smoothing, room, added maps), JSON-ready."""
        with self._lock:  # the pipeline and the mode shown, of one settings change
            mode, room = self.mode, _room_of(self.pipeline)
        return {"extrapolation": str(mode),
                "smoothing_half_life_s": self.smooth_half_life_s,
                "room": room is not None,
                "room_available": self.room is not None,
                "added_maps": len(self.added_maps),
                "added_weight": self.added["weight"],
                "added_constant": self.added["constant"]}

    def _on_record(self, record: dict) -> None:
        record = self.decorate(dict(record))
        estimate = self._pending
        frame = self._tap.take(record["frame"]) if self._preview_clients > 0 else None
        with self._lock:
            self.frames += 1
            self._snapshot = Snapshot(record, estimate, frame, self._snapshot.version + 1)
        self._wake()

    def _wake(self) -> None:
        loop = self._loop
        if loop is not None and not loop.is_closed():
            loop.call_soon_threadsafe(self._set_all)

    def _set_all(self) -> None:
        for event in list(self._waiters):
            event.set()

    # -- the clients' side (event loop) -------------------------------------------------
    def snapshot(self) -> Snapshot:
        """The newest estimate's snapshot (a consistent copy: one lock).

        Returns
        -------
        Snapshot
        """
        with self._lock:
            return self._snapshot

    def waiter(self) -> asyncio.Event:
        """A client's event, set whenever a new estimate is published (clear it after each).

        Returns
        -------
        asyncio.Event : registered until `drop`.
        """
        event = asyncio.Event()
        self._waiters.add(event)
        return event

    def drop(self, event: asyncio.Event) -> None:
        """Forget a client's event (`waiter`).

        Parameters
        ----------
        event : the event `waiter` gave.
        """
        self._waiters.discard(event)

    @property
    def clients(self) -> int:
        """How many clients wait for estimates now (their `waiter` events)."""
        return len(self._waiters)


def _room_of(pipeline):
    """The room the pipeline's fill reads (the room fill's option), or None."""
    return pipeline.settings.extrapolation.options.get("room")


def preview_images(frame_linear: np.ndarray, pipeline, width: int
                   ) -> list[tuple[str, np.ndarray, bytes]]:
    """The camera preview of one frame: [("frame", image, JPEG), ("mirror_ball", image,
    JPEG)]. The frame is resized to `width` (its aspect kept); the mirror ball is the frame on
    the virtual mirror ball as the pipeline maps it (`Pipeline.shown_angular`: the angular map,
    unseen directions black), width x width. Both in 8-bit sRGB at the camera's own exposure
    (a webcam's frame comes back as it was delivered).

    Parameters
    ----------
    frame_linear : (H, W, 3) float32 linear RGB camera frame.
    pipeline : the camlight.pipeline.Pipeline that maps it.
    width : the frame preview's width in pixels (and the mirror ball's side).

    Returns
    -------
    list of (str, ndarray, bytes) : (name, the uint8 RGB image, its JPEG at quality 85).
    """
    width = int(width)
    h, w = frame_linear.shape[:2]
    height = max(1, round(h * width / w))
    small = cv2.resize(frame_linear, (width, height), interpolation=cv2.INTER_AREA)
    ball = cv2.resize(pipeline.shown_angular(frame_linear), (width, width),
                      interpolation=cv2.INTER_AREA)
    out = []
    for name, image in (("frame", small), ("mirror_ball", ball)):
        rgb8 = to_preview(image, 1.0)
        ok, buf = cv2.imencode(".jpg", np.ascontiguousarray(rgb8[..., ::-1]),
                               [cv2.IMWRITE_JPEG_QUALITY, 85])
        if not ok:  # pragma: no cover - OpenCV encodes any 8-bit RGB image
            raise InputError(f"preview: cannot encode the {name} as JPEG")
        out.append((name, rgb8, buf.tobytes()))
    return out


def estimate_maps(estimate, which: str) -> EnvMap:
    """The diffuse or glossy map of an estimate as an angular EnvMap, its corners (outside
    the disc, 0 in the estimate) holding the rim's values (`rim_extended`)."""
    if which == "diffuse":
        return EnvMap(rim_extended(estimate.diffuse), "angular")
    if which == "glossy":
        return EnvMap(rim_extended(estimate.glossy), "angular")
    raise InputError(f"map {which!r}: expected diffuse or glossy")


