"""Room capture speed and memory (the targets: registration + accumulation at least
30 frames/s on 640x480; a 60 s capture at 30 fps under 500 MB resident; live --room at most
0.5 ms a frame more than without).

    python benchmarks/bench_room.py [--panorama PATH] [--seconds S] [--skip-memory]
    python benchmarks/bench_room.py --bracket auto --skip-memory    # a bracketed sweep

1. A simulated sweep (camlight.room.sweep) of a test panorama at 640x480, rendered once.
2. capture_room on its frames, timed: frames/s of the whole capture (registration, online
   accumulation, the final refined pass, the fill), and of registration and accumulation alone.
3. Memory: a child process captures 60 s (the sweep played forward and back to 1800 frames) and
   reports its peak resident set size, and its size before the capture.
4. Live: the pipeline's fast path per frame with and without the room fill (medians, same
   process, the same frame).
With --bracket the sweep alternates the camera's exposure with darker stops
(camlight.room.capture.SweepBracket) and the capture places the darker frames: its frames/s in
all are those of a bracketed capture.
Prints the load average beside the figures: the machine is shared.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
LOBBY = ROOT / "tests" / "data" / "envmaps" / "pmndrs_lobby.exr"
CACHE = Path(os.environ.get("TMPDIR", "/tmp")) / "camlight_bench_room_sweep.npz"


def sweep_frames(panorama: Path, seconds: float, bracket: str | None = None):
    from camlight.camera import Camera
    from camlight.evaluation import load_panorama
    from camlight.room.capture import SweepBracket
    from camlight.room.sweep import SweepPath, simulate_sweep

    cache = CACHE if bracket is None else CACHE.with_suffix(".bracket.npz")
    if cache.is_file():
        z = np.load(cache)
        if str(z["panorama"]) == str(panorama) and float(z["seconds"]) == seconds and \
                str(z["bracket"]) == str(bracket):
            return z["codes"], z["rotations"], z["exposure_ev"]
    cam = Camera.from_degrees(640, 480, 62.0, 48.0)
    t = time.perf_counter()
    sweep = simulate_sweep(load_panorama(panorama), cam, SweepPath(seconds=seconds),
                           exposure=SweepBracket(bracket) if bracket else None)
    print(f"rendered the {seconds:g} s sweep at 640x480 in {time.perf_counter() - t:.0f} s")
    np.savez(cache, codes=sweep.codes, rotations=sweep.world_from_camera,
             exposure_ev=sweep.exposure_ev, panorama=str(panorama), seconds=seconds,
             bracket=str(bracket))
    return sweep.codes, sweep.world_from_camera, sweep.exposure_ev


def bench_capture(codes, exposure_ev=None) -> dict:
    from camlight.camera import Camera
    from camlight.room.accumulate import RoomAccumulator
    from camlight.room.capture import TRACK_EV, capture_room
    from camlight.room.registration import RotationTracker

    cam = Camera.from_degrees(640, 480, 62.0, 48.0)
    frames = list(codes)
    t, c0 = time.perf_counter(), time.process_time()
    room = capture_room(frames, cam, exposure_ev=exposure_ev)
    total, total_cpu = time.perf_counter() - t, time.process_time() - c0
    # registration alone does what the capture's tracking does: a bracket's darker frames are
    # set aside (placed later, not tracked) and the turn over them spans several intervals
    evs = np.zeros(len(frames)) if exposure_ev is None else np.asarray(exposure_ev, float)
    tracked = [i for i in range(len(frames)) if i == 0 or evs[i] >= -TRACK_EV]
    tracker = RotationTracker(cam)
    t, c0 = time.perf_counter(), time.process_time()
    steps = [1, *np.diff(tracked)]  # the frame intervals since the last tracked frame
    results = [tracker.add(frames[i], steps=int(n)) for i, n in zip(tracked, steps)]
    track, track_cpu = time.perf_counter() - t, time.process_time() - c0
    acc = RoomAccumulator(cam)
    t, c0 = time.perf_counter(), time.process_time()
    for c, r in zip((frames[i] for i in tracked), results):
        if r.rotation is not None:
            acc.add(acc.reduce(c), r.rotation)
    accumulate, accumulate_cpu = time.perf_counter() - t, time.process_time() - c0
    n = len(frames)
    return {"frames": n, "capture_fps": n / total, "registration_fps": n / track,
            "accumulation_fps": n / accumulate, "capture_fps_cpu": n / total_cpu,
            "registration_fps_cpu": n / track_cpu, "accumulation_fps_cpu": n / accumulate_cpu,
            "frames_used": room.info["frames_used"],
            "coverage_sphere": room.info["coverage_sphere"]}


def memory_child(seconds: float) -> None:
    """In a child process: capture 60 s of frames (the sweep forward and back), print JSON."""
    from camlight.camera import Camera
    from camlight.room.capture import capture_room

    z = np.load(CACHE)
    codes = z["codes"]
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    def frames():
        n, step, i = 0, 1, 0
        while n < int(seconds * 30):
            yield codes[i]
            n += 1
            if not 0 <= i + step < len(codes):
                step = -step
            i += step

    room = capture_room(frames(), Camera.from_degrees(640, 480, 62.0, 48.0))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"rss_before_mb": before, "rss_peak_mb": peak,
                      "frames": room.info["frames"], "frames_used": room.info["frames_used"]}))


def bench_live(room_path: Path) -> dict:
    """The live path (fast filter, maps only) per 640x480 frame, with and without the room,
    interleaved frame by frame so that the shared machine's load falls on both alike."""
    from camlight.capture import default_webcam, simulate_webcam
    from camlight.evaluation import load_panorama
    from camlight.extrapolation import Extrapolation
    from camlight.pipeline import Pipeline, Settings
    from camlight.room import RoomMap

    cam = default_webcam().with_size(640, 480)
    frame = simulate_webcam(load_panorama(LOBBY), cam).linear
    room = RoomMap.load(room_path)
    with_room = Settings(extrapolation=Extrapolation("room", {"room": room}))
    pipes = {"without": Pipeline(cam, Settings()), "with_room": Pipeline(cam, with_room)}
    for pipe in pipes.values():
        pipe.process(frame, maps_only=True)  # the per-camera precomputation, once
    times: dict[str, list[float]] = {k: [] for k in pipes}
    for _ in range(100):
        for label, pipe in pipes.items():
            t = time.perf_counter()
            pipe.process(frame, maps_only=True)
            times[label].append(time.perf_counter() - t)
    out = {f"{k}_ms": 1e3 * float(np.median(v)) for k, v in times.items()}
    out["extra_ms"] = out["with_room_ms"] - out["without_ms"]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--panorama", type=Path, default=LOBBY)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--skip-memory", action="store_true")
    ap.add_argument("--bracket", default=None, help="auto or EV stops: a bracketed sweep")
    ap.add_argument("--live-only", action="store_true", help="only the live figure (--room)")
    ap.add_argument("--memory-child", type=float, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--room", type=Path, default=None,
                    help="a ROOM.exr for the live figure (default: the one captured here)")
    args = ap.parse_args()
    if args.memory_child is not None:
        memory_child(args.memory_child)
        return
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if args.live_only:
        live = bench_live(args.room)
        print(f"live fast path per 640x480 frame: {live['without_ms']:.2f} ms without, "
              f"{live['with_room_ms']:.2f} ms with the room ({live['extra_ms']:+.2f} ms)")
        return
    codes, _, evs = sweep_frames(args.panorama, args.seconds, args.bracket)
    cap = bench_capture(codes, evs if args.bracket else None)
    if args.bracket:
        stops = sorted({float(e) for e in np.round(evs, 2)})
        print(f"bracketed sweep ({args.bracket}): EV {stops}")
    print(f"capture of {cap['frames']} frames at 640x480: {cap['capture_fps']:.1f} frames/s in "
          f"all (registration alone {cap['registration_fps']:.1f}, accumulation alone "
          f"{cap['accumulation_fps']:.1f}); {cap['frames_used']} registered, "
          f"{100 * cap['coverage_sphere']:.1f}% of the sphere")
    print(f"  per CPU second (this process's CPU time, all threads): {cap['capture_fps_cpu']:.1f}"
          f" in all, registration {cap['registration_fps_cpu']:.1f}, accumulation "
          f"{cap['accumulation_fps_cpu']:.1f}")
    if not args.skip_memory:
        r = subprocess.run([sys.executable, __file__, "--memory-child", "60"],
                           capture_output=True, text=True, check=True)
        mem = json.loads(r.stdout.strip().splitlines()[-1])
        print(f"60 s capture ({mem['frames']} frames, {mem['frames_used']} registered): peak "
              f"resident {mem['rss_peak_mb']:.0f} MB (before the capture "
              f"{mem['rss_before_mb']:.0f} MB)")
    room_path = args.room
    if room_path is None:
        import tempfile

        from camlight.camera import Camera
        from camlight.room.capture import capture_room
        room = capture_room(list(codes), Camera.from_degrees(640, 480, 62.0, 48.0))
        room_path = Path(tempfile.mkdtemp()) / "ROOM.exr"
        room.save(room_path)
    live = bench_live(room_path)
    if live:
        print(f"live fast path per 640x480 frame: {live['without_ms']:.2f} ms without, "
              f"{live['with_room_ms']:.2f} ms with the room ({live['extra_ms']:+.2f} ms)")
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
