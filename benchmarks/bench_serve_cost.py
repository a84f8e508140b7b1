"""What a request may cost `camlight serve` (docs/serve.md, "Bounded cost"): a real `camlight
serve` process on the simulated webcam (640x480, 30 frames/s), and

1. the server's estimates per second with no client, then while 4 clients ask over and over
   for the most expensive map each layout allows (`/maps` at the caps: angular 128, lat-long
   256; a WebSocket subscription to 4 cube maps of 128) for --seconds each;
2. the maps it made (`maps_made`: once per estimate, whoever asks), the CPU seconds its map
   worker spent on them (`maps_cpu_s`, the worker thread's own CPU time) per answered request,
   and the most one map took; beside the server's CPU per estimate at idle (its /proc utime +
   stime over its estimates);
3. what the request that cost 32 s before (glossy.exr?size=512&layout=angular) gets now.

    python benchmarks/bench_serve_cost.py [--seconds 10] [--json out.json]

Prints the figures and the load average (the machine is shared: read the load).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(__file__))
from bench_serve import start_server, stop  # noqa: E402


def _cpu_s(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _health(port: int) -> dict:
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=30) as r:
        return json.loads(r.read())


def _window(pid: int, port: int, seconds: float, load=None) -> dict:
    """Estimates/s, server CPU and requests over `seconds` while `load` (a callable run by 4
    threads until told to stop, returning the requests it made) runs."""
    stop_flag = threading.Event()
    counts: list[int] = []
    threads = [threading.Thread(target=lambda: counts.append(load(stop_flag)))
               for _ in range(4 if load else 0)]
    before, cpu0, t0 = _health(port), _cpu_s(pid), time.monotonic()
    for t in threads:
        t.start()
    time.sleep(seconds)
    after, cpu1, t1 = _health(port), _cpu_s(pid), time.monotonic()
    stop_flag.set()
    for t in threads:
        t.join(timeout=60)
    dt = t1 - t0
    made = after["maps_made"] - before["maps_made"]
    maps_cpu = after["maps_cpu_s"] - before["maps_cpu_s"]
    return {"estimates_per_s": round((after["frames"] - before["frames"]) / dt, 2),
            "server_cpu_per_s": round((cpu1 - cpu0) / dt, 3),
            "requests": sum(counts), "seconds": round(dt, 2), "maps_made": made,
            "maps_cpu_s": round(maps_cpu, 3),
            "maps_cpu_s_per_request": round(maps_cpu / max(sum(counts), 1), 4),
            "maps_max_cpu_s": after["maps_max_cpu_s"]}


def _http_load(port: int, path: str):
    def run(stop_flag) -> int:
        n = 0
        while not stop_flag.is_set():
            with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=60) as r:
                r.read()
            n += 1
        return n
    return run


def _ws_load(port: int):
    from websockets.sync.client import connect

    sub = {"type": "subscribe", "maps": [{"map": m, "layout": "cube", "size": 128,
                                          "for": e} for m in ("diffuse", "glossy")
                                         for e in ("three", "filament")]}

    def run(stop_flag) -> int:
        n = 0
        with connect(f"ws://127.0.0.1:{port}/ws", max_size=None) as ws:
            ws.send(json.dumps(sub))
            while not stop_flag.is_set():
                if isinstance(ws.recv(timeout=30), bytes):
                    n += 1
        return n
    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    proc, port = start_server("--source", "sim:demo", "--resolution", "640x480")
    try:
        while _health(port)["frames"] < 10:
            time.sleep(0.2)
        results = {"load_average": os.getloadavg()}
        results["idle"] = idle = _window(proc.pid, port, args.seconds)
        idle["server_cpu_s_per_estimate"] = round(idle["server_cpu_per_s"]
                                                  / max(idle["estimates_per_s"], 1e-9), 4)
        for name, load in (
                ("angular_64", _http_load(port, "/maps/glossy.exr?size=64&layout=angular")),
                ("latlong_256", _http_load(port, "/maps/glossy.exr?size=256&layout=latlong")),
                ("ws_4_cubes_128", _ws_load(port))):
            results[name] = _window(proc.pid, port, args.seconds, load)
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/maps/glossy.exr?size=512&"
                                   "layout=angular", timeout=30)
            results["old_worst"] = "answered"
        except urllib.error.HTTPError as exc:
            results["old_worst"] = f"{exc.code}: {json.loads(exc.read())['error']}"
        results["load_average_after"] = os.getloadavg()
    finally:
        stop(proc)
    for name, value in results.items():
        print(f"{name}: {value}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
