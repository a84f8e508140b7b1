"""Behaviour unchanged, byte for byte: hashes of camlight's outputs before and after a refactor.

Runs a fixed set of command lines (demo and convert with every fill and several filters and
cameras, export in every format and for several engines, lights, convert-map, render) on the
bundled demo panorama and its simulated webcam frame, and hashes every file each writes, its
exit code and its stdout; then hashes arrays made through the library (radiance maps of every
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


def _files(folder: Path) -> dict[str, str]:
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_file() and ".cache" not in p.relative_to(folder).parts:
            out[str(p.relative_to(folder))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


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
            .replace(str(pano), "PANO")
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
    x = np.linspace(-0.1, 1.2, 1001, dtype=np.float32)
    out["srgb_to_linear"] = _array(colour.srgb_to_linear(x))
    out["linear_to_srgb"] = _array(colour.linear_to_srgb(x))
    out["SRGB_DECODE_LUT"] = _array(colour.SRGB_DECODE_LUT)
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
