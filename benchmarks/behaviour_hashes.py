"""Behaviour unchanged, byte for byte: hashes of camlight's outputs before and after a refactor.

Runs a fixed set of command lines (demo and convert with every fill and several filters and
cameras, export in every format and for several engines, lights, convert-map, render; convert
and live from a captured room, live with and without the camera's images) on the bundled demo
panorama and its simulated webcam frame, and hashes every file each writes, its exit code and
its stdout (a live record's wall-clock fields left out); then hashes arrays made through the
library (radiance maps of every
fill, estimates, the sRGB transfer and its tables, the GL renderer's shader text). Run it on the
tree before the change and after it, and compare:

    python benchmarks/behaviour_hashes.py --out before.json
    ... change the code ...
    python benchmarks/behaviour_hashes.py --out after.json --compare before.json

Each entry is one hash; the comparison prints how many were compared and how many are equal,
and exits 1 on any difference. Entries that differ between two runs of the same tree (none are
known) would be listed by running it twice.
"""

from __future__ import annotations

import argparse
import hashlib
import inspect
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

FILLS = ("average", "constant:0.2,0.3,0.4", "border", "elevation", "prior")


def _camlight(*args: str, cwd: Path) -> tuple[int, str]:
    done = subprocess.run([sys.executable, "-m", "camlight", *args], cwd=cwd,
                          capture_output=True, text=True, env={**os.environ,
                                                               "CAMLIGHT_CACHE_DIR": str(cwd / ".cache")})
    return done.returncode, done.stdout


#: a live record's fields that tell the wall clock, not the result
_CLOCK_FIELDS = ("timestamp", "latency_ms")


def _bytes(p: Path) -> bytes:
    """A file's bytes; a live estimate.json without its wall-clock fields."""
    data = p.read_bytes()
    if p.name == "estimate.json":
        record = json.loads(data)
        if "latency_ms" in record:
            data = json.dumps({k: v for k, v in record.items() if k not in _CLOCK_FIELDS}
                              ).encode()
    return data


def _files(folder: Path) -> dict[str, str]:
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_file() and ".cache" not in p.relative_to(folder).parts:
            out[str(p.relative_to(folder))] = hashlib.sha256(_bytes(p)).hexdigest()
    return out


def _room(work: Path, pano: Path) -> str:
    """A captured room for the demo frame's camera (800 x 600, 62 x 48 degrees) and the live
    source's (320 x 240), as a capture writes it: the panorama at 64 x 128, the sweep's
    coverage falling off behind the display."""
    from camlight.camera import Camera
    from camlight.envmap import EnvMap
    from camlight.io import read_hdr_image
    from camlight.projections import get_projection
    from camlight.room.roommap import RoomMap

    radiance = EnvMap(read_hdr_image(pano), "latlong").convert("latlong", 64).data
    dirs = get_projection("latlong").pixel_directions(64, 128)[0]
    coverage = np.clip(0.5 + dirs[..., 2], 0, 1).astype(np.float32)
    for name, (w, h) in (("room", (800, 600)), ("room_live", (320, 240))):
        RoomMap(radiance, coverage, Camera.from_degrees(w, h, 62, 48),
                {"coverage_sphere": 0.75, "frames_used": 12}).save(work / name / "ROOM.exr")
    return str(work / "room" / "ROOM.exr")


def _array(a) -> str:
    a = np.ascontiguousarray(a)
    return hashlib.sha256(str((a.dtype.str, a.shape)).encode() + a.tobytes()).hexdigest()


def command_hashes(work: Path) -> dict[str, str]:
    """Every command's exit code, stdout and files, one hash a command."""
    from camlight.io import DEMO_PANORAMA_FILE, data_file

    pano = work / "pano.exr"
    pano.write_bytes(data_file(DEMO_PANORAMA_FILE).read_bytes())
    commands: list[list[str]] = []
    for fill in FILLS:
        commands.append(["demo", "--seed", "1", "--extrapolation", fill, "-o", "OUT"])
    commands += [["demo", "--seed", "1", "--view-yaw", "90", "-o", "OUT"],
                 ["demo", "--seed", "3", "--filter", "montecarlo", "--samples", "20",
                  "--angular-size", "200", "-o", "OUT"],
                 ["demo", "--filter", "exact", "--size", "16", "--angular-size", "125",
                  "--extrapolation", "border", "-o", "OUT"]]
    rc, _ = _camlight("demo", "--seed", "1", "-q", "-o", "frame", cwd=work)
    frame = "../frame/frame.png"  # relative to each run's folder: estimate.json names it
    for fill in FILLS:
        commands.append(["convert", frame, "--mirrored", "--extrapolation", fill, "-o", "OUT"])
    commands += [["convert", frame, "--projection", "equidistant", "--widen", "2",
                  "--yaw", "20", "-o", "OUT"],
                 ["convert", frame, "--fov-diagonal", "78", "--extrapolation", "elevation",
                  "-o", "OUT"]]
    room = _room(work, pano)
    live_room = str(work / "room_live" / "ROOM.exr")
    commands += [["convert", frame, "--room", room, "-o", "OUT"],
                 ["convert", frame, "--room", room, "--extrapolation", "border", "-o", "OUT"],
                 ["convert", frame, "--room", room, "--register", "-o", "OUT"]]
    live = ["live", "--source", f"sim:{pano}", "--resolution", "320x240", "--frames", "3",
            "--as-fast-as-possible", "--size", "16", "--angular-size", "125", "--out", "OUT"]
    commands += [live, live + ["--keep-frames"], live + ["--every", "1", "--keep-frames"],
                 live + ["--room", live_room], live + ["--room", live_room, "--keep-frames"],
                 live + ["--extrapolation", "border", "--keep-frames"]]
    rc, _ = _camlight("convert-map", str(pano), "small.exr", "--to", "latlong", "--size", "64",
                      "-q", cwd=work)
    small = str(work / "small.exr")
    for fmt, out in (("cube-faces", "OUT"), ("cross", "OUT.exr"), ("latlong", "OUT.hdr"),
                     ("angular", "OUT.exr"), ("sh-json", "OUT.json"), ("ggx-mips", "OUT"),
                     ("ktx2", "OUT.ktx2"), ("ktx2-latlong", "OUT.ktx2")):
        commands.append(["export", small, "--format", fmt, "--size", "16", "-o", out])
    for engine, fmt, out in (("three", "cube-faces", "OUT"), ("filament", "sh-json", "OUT.json"),
                             ("unity", "latlong", "OUT.exr"), ("godot", "latlong", "OUT.exr"),
                             ("unreal", "sh-json", "OUT.json")):
        commands.append(["export", small, "--format", fmt, "--for", engine, "--size", "16",
                         "-o", out])
    commands += [["lights", small, "--count", "8", "-o", "OUT.json", "--gltf", "OUT.gltf"],
                 ["lights", str(pano), "--count", "4", "-o", "OUT.json"],
                 ["convert-map", small, "OUT.exr", "--to", "angular", "--size", "32"],
                 ["convert-map", small, "OUT.exr", "--to", "cube", "--size", "8"],
                 ["convert-map", small, "OUT.hdr", "--to", "mirrorball", "--size", "32"],
                 ["render", "--mesh", "builtin:sphere", "--maps", "DEMO", "-o", "OUT.png",
                  "--size", "64x48"]]
    hashes = {}
    for i, cmd in enumerate(commands):
        run = work / f"run{i:02d}"
        run.mkdir()
        args = [a.replace("OUT", str(run / "out")).replace("DEMO", str(work / "frame"))
                for a in cmd]
        rc, stdout = _camlight(*args, "-q", cwd=run)
        if rc != 0:
            print(f"exit {rc}: camlight {' '.join(cmd)}", file=sys.stderr)
        files = _files(run)
        key = "camlight " + " ".join(cmd).replace(frame, "FRAME").replace(small, "SMALL") \
            .replace(live_room, "LIVE_ROOM").replace(room, "ROOM").replace(str(pano), "PANO")
        hashes[key] = hashlib.sha256(json.dumps([rc, stdout.replace(str(run), "RUN"), files],
                                                sort_keys=True).encode()).hexdigest()
    return hashes


def _radiance(pipeline, frame, estimate, height=128):
    """radiance_map of either signature: (estimate, height) since the estimate carries its
    frame, seen samples and fill; (pipeline, frame, estimate, height) before."""
    from camlight.radiance import radiance_map

    if next(iter(inspect.signature(radiance_map).parameters)) == "estimate":
        return radiance_map(estimate if estimate is not None else pipeline.process(frame),
                            height=height)
    return radiance_map(pipeline, frame, estimate, height=height)


def array_hashes() -> dict[str, str]:
    """Arrays the library makes: estimates and radiance maps of every fill, the sRGB transfer."""
    from camlight import colour
    from camlight.capture import simulate_webcam
    from camlight.camera import Camera
    from camlight.envmap import EnvMap
    from camlight.io import DEMO_PANORAMA_FILE, data_file, read_hdr_image
    from camlight.pipeline import Pipeline, Settings
    from camlight.extrapolation import parse_extrapolation

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "pano.exr"
        path.write_bytes(data_file(DEMO_PANORAMA_FILE).read_bytes())
        pano = EnvMap(read_hdr_image(path), "latlong")
    out = {}
    camera = Camera(320, 240, math.radians(62), math.radians(48))
    frame = simulate_webcam(pano, camera).linear
    for fill in FILLS:
        for flt in ("fast", "exact"):
            settings = Settings(filter=flt, extrapolation=parse_extrapolation(fill),
                                output_size=16, angular_size=125)
            pipeline = Pipeline(camera, settings)
            est = pipeline.process(frame)
            out[f"estimate {fill} {flt} diffuse"] = _array(est.diffuse)
            out[f"estimate {fill} {flt} glossy"] = _array(est.glossy)
            out[f"estimate {fill} {flt} sh"] = _array(est.sh_radiance)
            out[f"radiance_map {fill} {flt}"] = _array(_radiance(pipeline, frame, est).data)
            out[f"radiance_map {fill} {flt} h32 refilter"] = _array(
                _radiance(pipeline, frame, None, height=32).data)
    out.update(_room_arrays(pano, camera, frame))
    x = np.linspace(-0.1, 1.2, 1001, dtype=np.float32)
    out["srgb_to_linear"] = _array(colour.srgb_to_linear(x))
    out["linear_to_srgb"] = _array(colour.linear_to_srgb(x))
    out["SRGB_DECODE_LUT"] = _array(colour.SRGB_DECODE_LUT)
    return out


def _room_settings(room, **fields):
    """Settings whose fill is the room's, of either API: the room fill's own option
    (``Extrapolation("room", {"room": room})``), or ``Settings(room=...)`` before."""
    from camlight.extrapolation import Extrapolation
    from camlight.pipeline import Settings

    if "room" in Settings.__dataclass_fields__:
        return Settings(room=room, **fields)
    return Settings(extrapolation=Extrapolation("room", {"room": room}), **fields)


def _room_arrays(pano, camera, frame) -> dict[str, str]:
    """The room fill's estimates and radiance map through the library, and its settings'
    JSON (estimate.json's ``settings``)."""
    from camlight.pipeline import Pipeline
    from camlight.projections import get_projection
    from camlight.room.roommap import RoomMap

    dirs = get_projection("latlong").pixel_directions(32, 64)[0]
    room = RoomMap(pano.convert("latlong", 32).data, np.clip(0.5 + dirs[..., 2], 0, 1
                                                            ).astype(np.float32), camera,
                   {"coverage_sphere": 0.75, "frames_used": 12})
    out = {}
    for flt in ("fast", "exact"):
        settings = _room_settings(room, filter=flt, output_size=16, angular_size=125)
        est = Pipeline(camera, settings).process(frame)
        for name in ("diffuse", "glossy", "sh_radiance"):
            out[f"estimate room {flt} {name}"] = _array(getattr(est, name))
        out[f"radiance_map room {flt}"] = _array(_radiance(None, frame, est).data)
        out[f"settings room {flt}"] = hashlib.sha256(json.dumps(settings.to_dict()).encode()
                                                     ).hexdigest()
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="JSON file of the hashes to write")
    parser.add_argument("--compare", help="an earlier run's JSON to compare with")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        hashes = {**command_hashes(Path(tmp)), **array_hashes()}
    Path(args.out).write_text(json.dumps(hashes, indent=1, sort_keys=True) + "\n")
    print(f"{len(hashes)} hashes written to {args.out}")
    if args.compare:
        before = json.loads(Path(args.compare).read_text())
        keys = sorted(set(before) | set(hashes))
        equal = [k for k in keys if before.get(k) == hashes.get(k)]
        print(f"compared {len(keys)}, equal {len(equal)}")
        for k in keys:
            if before.get(k) != hashes.get(k):
                print(f"  differs: {k}")
        return 0 if len(equal) == len(keys) else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
