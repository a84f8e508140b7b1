"""`camlight serve` against its targets (latency, 8 clients, a slow client's memory), each
server a real `camlight serve` process on loopback, the clients real WebSocket clients
(docs/serve.md):

1. latency from a frame's arrival to its estimate on the WebSocket: the browser-camera source
   (`--source browser`); a client sends one JPEG frame (640x480) at a time and times the
   estimate of that frame coming back (the send and the JPEG decode included), and the server's
   own frame -> estimate time from the record (`latency_ms`); p50 / p95;
2. 8 clients at once on the simulated webcam at 30 frames/s: estimates per second each
   client receives, and the delay from the estimate's time stamp to its arrival;
3. one client that never reads (subscribed to 150 kB of maps per estimate, so that any queue
   would show at once) beside a normal one, for --slow-seconds (default 120): the server's
   resident memory every 5 s.

    python benchmarks/bench_serve.py [--json benchmarks/serve_results.json] [--picture benchmarks/serve.png]

Prints the figures and the machine's load average (the machine is shared: read the load).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_server(*args: str) -> tuple[subprocess.Popen, int]:
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "camlight", "serve", "--port", str(port),
                             *args], stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            text=True)
    import urllib.request
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=1).read()
            return proc, port
        except OSError:
            if proc.poll() is not None:
                raise RuntimeError(proc.stderr.read())
            time.sleep(0.2)
    proc.kill()
    raise RuntimeError("the server did not start")


def rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def stop(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()


def pct(values, q) -> float:
    return float(np.percentile(values, q)) if len(values) else float("nan")


async def bench_latency(port: int, frames: int) -> dict:
    from websockets.asyncio.client import connect

    rng = np.random.default_rng(0)
    images = []
    for k in range(8):  # a few different real-looking frames: gradients plus noise
        y, x = np.mgrid[0:480, 0:640]
        img = np.stack([(x / 640 * 255), (y / 480 * 200), np.full_like(x, 40 + 20 * k)], -1)
        img = np.clip(img + rng.normal(0, 8, img.shape), 0, 255).astype(np.uint8)
        images.append(cv2.imencode(".jpg", img[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, 85])[1]
                      .tobytes())
    round_trip, server = [], []
    async with connect(f"ws://127.0.0.1:{port}/ws", max_size=None) as ws:
        await ws.send(json.dumps({"type": "subscribe"}))
        seen = -1
        for i in range(frames + 5):
            t0 = time.perf_counter()
            await ws.send(images[i % len(images)])
            while True:
                rec = json.loads(await ws.recv())
                if rec.get("frame", -1) > seen:
                    seen = rec["frame"]
                    break
            if i >= 5:  # the first frames build the per-camera operator
                round_trip.append((time.perf_counter() - t0) * 1e3)
                server.append(rec["latency_ms"])
    # the baseline, in this process: the same frames decoded and through the same pipeline
    # (default settings, the 62x48 webcam), with no server around them
    from camlight.io import decode_8bit
    from camlight.pipeline import Pipeline, Settings
    from camlight.sources import SourceOptions
    pipeline = Pipeline(SourceOptions(fov_deg=(62.0, 48.0)).camera(640, 480), Settings())
    alone = []
    for i in range(frames + 5):
        t0 = time.perf_counter()
        bgr = cv2.imdecode(np.frombuffer(images[i % len(images)], np.uint8), cv2.IMREAD_COLOR)
        pipeline.process(decode_8bit(np.ascontiguousarray(bgr[..., ::-1])), maps_only=True)
        if i >= 5:
            alone.append((time.perf_counter() - t0) * 1e3)
    return {"frames": len(round_trip),
            "baseline_decode_and_pipeline_ms_p50": pct(alone, 50),
            "baseline_decode_and_pipeline_ms_p95": pct(alone, 95),
            "round_trip_ms_p50": pct(round_trip, 50), "round_trip_ms_p95": pct(round_trip, 95),
            "server_frame_to_estimate_ms_p50": pct(server, 50),
            "server_frame_to_estimate_ms_p95": pct(server, 95)}


async def bench_clients(port: int, clients: int, seconds: float) -> dict:
    from websockets.asyncio.client import connect

    async def client(k):
        got, delay = [], []
        async with connect(f"ws://127.0.0.1:{port}/ws", max_size=None) as ws:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                try:
                    msg = await asyncio.wait_for(ws.recv(), timeout=1.0)
                except TimeoutError:
                    continue
                rec = json.loads(msg)
                got.append(rec["frame"])
                delay.append((time.time() - rec["timestamp"]) * 1e3)
        return got, delay

    results = await asyncio.gather(*(client(k) for k in range(clients)))
    rates = [len(g) / seconds for g, _ in results]
    delays = [d for _, ds in results for d in ds]
    return {"clients": clients, "seconds": seconds, "rate_per_client_min": min(rates),
            "rate_per_client_median": float(np.median(rates)),
            "estimate_to_client_ms_p50": pct(delays, 50),
            "estimate_to_client_ms_p95": pct(delays, 95)}


async def bench_slow_client(port: int, pid: int, seconds: float) -> dict:
    from websockets.asyncio.client import connect

    samples = []
    slow = await connect(f"ws://127.0.0.1:{port}/ws", max_size=None, max_queue=1)
    await slow.send(json.dumps({"type": "subscribe",
                                "maps": {"map": "glossy", "layout": "cube", "size": 64}}))
    received = 0
    async with connect(f"ws://127.0.0.1:{port}/ws", max_size=None) as ws:
        start = time.monotonic()
        next_sample = start
        while time.monotonic() - start < seconds:
            if time.monotonic() >= next_sample:
                samples.append((round(time.monotonic() - start, 1), rss_mib(pid)))
                next_sample += 5.0
            try:
                await asyncio.wait_for(ws.recv(), timeout=0.5)
                received += 1
            except TimeoutError:
                pass
        samples.append((round(time.monotonic() - start, 1), rss_mib(pid)))
    await slow.close()
    rss = np.array([s[1] for s in samples])
    t = np.array([s[0] for s in samples])
    later = t >= 20  # after the first estimates have filled the socket buffers
    slope = float(np.polyfit(t[later], rss[later], 1)[0] * 60) if later.sum() > 2 else float("nan")
    return {"seconds": seconds, "rss_mib": samples, "rss_start_mib": float(rss[0]),
            "rss_end_mib": float(rss[-1]), "rss_max_mib": float(rss.max()),
            "rss_slope_mib_per_min_after_20s": slope,
            "normal_client_rate": received / seconds}


def picture(slow: dict, path: Path) -> None:
    """RSS over time as a small line plot (OpenCV, no plotting library)."""
    w, h, pad = 640, 300, 40
    img = np.full((h, w, 3), 255, np.uint8)
    t = np.array([s[0] for s in slow["rss_mib"]])
    r = np.array([s[1] for s in slow["rss_mib"]])
    top = max(r.max() * 1.2, 1)
    pts = np.stack([pad + t / max(t.max(), 1) * (w - 2 * pad),
                    h - pad - r / top * (h - 2 * pad)], -1).astype(np.int32)
    cv2.polylines(img, [pts], False, (200, 60, 20), 2)
    cv2.line(img, (pad, h - pad), (w - pad, h - pad), (0, 0, 0), 1)
    cv2.line(img, (pad, pad), (pad, h - pad), (0, 0, 0), 1)
    cv2.putText(img, f"server RSS (MiB), 0..{top:.0f}, over {t.max():.0f} s, one client never "
                "reads", (pad, 25), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1)
    cv2.putText(img, f"start {r[0]:.0f} MiB  end {r[-1]:.0f} MiB  max {r.max():.0f} MiB",
                (pad, h - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1)
    cv2.imwrite(str(path), img)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--picture", type=Path, default=None)
    ap.add_argument("--frames", type=int, default=200, help="latency: frames sent")
    ap.add_argument("--clients-seconds", type=float, default=20.0)
    ap.add_argument("--slow-seconds", type=float, default=120.0)
    args = ap.parse_args()
    out = {"load_average_start": os.getloadavg(), "cpus": os.cpu_count()}

    proc, port = start_server("--source", "browser", "--resolution", "640x480")
    try:
        out["latency"] = asyncio.run(bench_latency(port, args.frames))
    finally:
        stop(proc)
    print("latency:", json.dumps(out["latency"]), flush=True)

    proc, port = start_server("--source", "sim:demo", "--fps", "30")
    try:
        time.sleep(2)
        out["clients_8"] = asyncio.run(bench_clients(port, 8, args.clients_seconds))
        out["clients_1"] = asyncio.run(bench_clients(port, 1, args.clients_seconds / 2))
    finally:
        stop(proc)
    print("8 clients:", json.dumps(out["clients_8"]), flush=True)
    print("1 client:", json.dumps(out["clients_1"]), flush=True)

    proc, port = start_server("--source", "sim:demo", "--fps", "30")
    try:
        time.sleep(2)
        out["slow_client"] = asyncio.run(bench_slow_client(port, proc.pid, args.slow_seconds))
    finally:
        stop(proc)
    s = out["slow_client"]
    print(f"slow client: RSS {s['rss_start_mib']:.1f} -> {s['rss_end_mib']:.1f} MiB "
          f"(max {s['rss_max_mib']:.1f}), slope after 20 s "
          f"{s['rss_slope_mib_per_min_after_20s']:+.2f} MiB/min; the normal client got "
          f"{s['normal_client_rate']:.1f} estimates/s", flush=True)
    out["load_average_end"] = os.getloadavg()
    print("load average:", out["load_average_start"], "->", out["load_average_end"])
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    if args.picture:
        picture(s, args.picture)
    return 0


if __name__ == "__main__":
    sys.exit(main())
