"""The maps `camlight serve` sends, made once per estimate: an estimate's map in an engine's
layout as float16 bytes (encode_maps), as an image file (.exr, .hdr, .png), and the cache that
makes each once on one low-priority worker thread whoever asks (MapCache).
"""

from __future__ import annotations

import asyncio
import contextlib
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from .. import engines
from ..colour import auto_exposure, to_preview
from ..io import write_hdr_image, write_png
from .hub import estimate_maps

__all__ = ["MapCache", "encode_maps"]


def encode_maps(estimate, which: str, layout: str, size: int, engine: engines.EnginePreset
                ) -> tuple[dict, bytes]:
    """A map of an estimate in an engine's layout as (header, float16 RGB bytes).

    layout "cube": six faces (6 N, N, 3) in px nx py ny pz nz order as the engine reads them
    (camlight.engines.engine_cube_faces, top row first); "latlong": (N, 2N, 3) in the engine's
    equirectangular formula; "angular": camlight's (N, N, 3) as it is.

    Parameters
    ----------
    estimate : the estimate whose map is sent.
    which : "diffuse" or "glossy".
    layout : "cube", "latlong" or "angular".
    size : N (a cube face's side, the lat-long's height, the angular map's side).
    engine : the preset whose axes and layout the map is given in.

    Returns
    -------
    header : {"type": "maps", "map", "layout", "engine", "shape", "dtype": "float16", "order"}.
    data : the map's bytes: float16 linear RGB, rows top first, clipped to [0, 65504].

    Raises
    ------
    ValueError
        For another layout.
    """
    envmap = estimate_maps(estimate, which)
    if layout == "cube":
        faces = engines.engine_cube_faces(envmap, engine, size, "hdr")
        data = np.concatenate([faces[name] for name in ("px", "nx", "py", "ny", "pz", "nz")])
    elif layout == "latlong":
        data = engines.engine_latlong(envmap, engine, size)
    elif layout == "angular":
        data = envmap.data if envmap.shape[0] == size else envmap.convert("angular", size).data
    else:
        raise ValueError(f"layout {layout!r}: expected cube, latlong or angular")
    data = np.ascontiguousarray(np.clip(data, 0, 65504), dtype=np.float16)
    header = {"type": "maps", "map": which, "layout": layout, "engine": engine.name,
              "shape": list(data.shape), "dtype": "float16", "order": "rows top first, RGB"}
    return header, data.tobytes()


class MapCache:
    """Maps made once per estimate, whoever asks: each (estimate version, what) is computed
    once on the cache's one worker thread, and every request for it while it is the newest
    estimate's shares that result (the WebSocket subscriptions of every client, /maps,
    /export). Entries of older estimates are dropped as new ones come. One worker: however
    many requests come at once, the maps take at most one core from the live loop.

    Used on the server's event loop.
    """

    def __init__(self):
        self._executor = ThreadPoolExecutor(max_workers=1, initializer=_lower_priority,
                                            thread_name_prefix="camlight-serve-maps")
        self._entries: dict[tuple, asyncio.Future] = {}
        self._newest = 0
        #: maps computed (each once per estimate and key)
        self.computed = 0
        #: CPU seconds the worker spent on them, in all and at most on one
        self.cpu_s = 0.0
        self.max_cpu_s = 0.0

    def _timed(self, fn, *args):
        started = time.thread_time()
        try:
            return fn(*args)
        finally:
            spent = time.thread_time() - started
            self.cpu_s += spent
            self.max_cpu_s = max(self.max_cpu_s, spent)

    async def get(self, version: int, key: tuple, fn, *args):
        """The result of `fn(*args)` for this estimate version and key, computed once.

        Parameters
        ----------
        version : the estimate's version (Snapshot.version).
        key : what is computed (hashable), besides the version.
        fn, *args : the computation, run on the worker thread.

        Returns
        -------
        object : what `fn` returns (an exception it raises is raised to every caller).
        """
        loop = asyncio.get_running_loop()
        if version > self._newest:
            self._newest = version
            self._entries = {k: f for k, f in self._entries.items() if k[0] >= version - 1}
        future = self._entries.get((version, key))
        if future is None:
            self.computed += 1
            future = loop.run_in_executor(self._executor, self._timed, fn, *args)
            if version >= self._newest - 1:
                self._entries[(version, key)] = future
        return await asyncio.shield(future)

    def close(self) -> None:
        """Stop the worker thread (after the computation it runs, if any)."""
        self._executor.shutdown(wait=False, cancel_futures=True)


def _lower_priority() -> None:
    """The map worker's thread runs at a lower priority (nice +10) than the live loop: under
    load the estimates come first."""
    import os
    import threading

    with contextlib.suppress(OSError, AttributeError):
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 10)


async def _cached_maps(state, snap, which, layout, size, preset):
    return await state.cache.get(snap.version, ("maps", which, layout, size, preset.name),
                                 encode_maps, snap.estimate, which, layout, size, preset)


def _encode_file(image: np.ndarray, ext: str) -> bytes:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"map.{ext}"
        if ext == "png":
            write_png(path, to_preview(image, auto_exposure(image)))
        else:
            write_hdr_image(path, image)
        return path.read_bytes()
