"""`camlight bench [--json FILE] [--frames N]`: the fast filter against the paper's Monte Carlo
mode, side by side in one process (docs/filtering.md).

At the paper's settings (800 x 600 frame -> 600 x 600 angular map -> 64 x 64 diffuse + glossy +
alpha; 50 samples for Monte Carlo) it reports median milliseconds per frame, per stage and in
total, for (a) the Monte Carlo mode, (b) the fast mode including the 600 x 600 angular map, (c)
the fast mode producing only the filtered maps and SH; each mode's accuracy against the exact
reference on every panorama of a folder seen through the simulated webcam; the temporal flicker
on a static scene with sensor noise; and the angular -> lat-long conversion of a 600 x 600 map to
512 x 256, with skylibs' same conversion where skylibs is installed (the `bench` extra).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..capture import default_webcam, simulate_webcam
from ..colour import EncodedFrame, YUV420Frame, luminance
from ..envmap import EnvMap
from ..errors import InputError
from ..extrapolation import Extrapolation
from ..filtering import exact_filter
from ..envmap import read_panorama
from ..io import decode_8bit
from ..pipeline import Pipeline, Settings
from ..projections import get_projection
from ..resample import resampler
from . import positive_int

#: the targets, checked and printed
TARGETS = {"fast_ms": 2.0, "fast_maps_only_ms": 0.5, "default_maps_only_ms": 0.5,
           "speedup_vs_mc": 20.0,
           "fast_rel_rmse_diffuse": 0.005, "fast_rel_rmse_glossy": 0.02,
           "convert_speedup_vs_skylibs": 50.0}


def _default_envmaps() -> Path | None:
    """The repository's own test panoramas (tests/data/envmaps) in a source checkout, if it is
    one; None otherwise (an installed package: the demo panorama)."""
    root = Path(__file__).resolve().parents[3]
    folder = root / "tests" / "data" / "envmaps"
    return folder if folder.is_dir() else None


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "bench", help="time and check the fast filter against the paper's Monte Carlo mode",
        description="Median milliseconds per frame (per stage and in total) of the Monte Carlo "
                    "and fast modes at the paper's settings, their accuracy against the exact "
                    "reference on a folder of panoramas, temporal flicker, and the angular -> "
                    "lat-long conversion against skylibs, all in one process.")
    p.add_argument("--frames", type=positive_int, default=200,
                   help="frames timed per mode (default 200)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the figures to FILE (JSON; '-': to stdout, the table then "
                        "goes to stderr)")
    p.add_argument("-o", "--out", metavar="DIR", default=None,
                   help="write bench.json and bench.png (the --picture) into DIR")
    p.add_argument("--envmaps", metavar="DIR", default=None,
                   help="folder of .exr/.hdr lat-long panoramas for the accuracy check "
                        "(default: the repository's tests/data/envmaps in a source checkout, "
                        "else the demo panorama)")
    p.add_argument("--panoramas", type=positive_int, default=None, metavar="K",
                   help="check only the first K panoramas (default all)")
    p.add_argument("--picture", metavar="PNG", default=None,
                   help="also write a picture: exact, fast and Monte Carlo maps of the demo "
                        "scene, their errors x 10, and the per-pixel flicker")
    p.set_defaults(outputs={"json": "file", "picture": "file", "out": "folder"},
                   stdout_outputs=("json",), func=run)


def _median_ms(samples) -> float:
    return float(np.median(samples) * 1e3)


def _time(fn, n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def _stages(steps, n: int) -> tuple[dict, float]:
    """Time a chain of stages n times: each step takes the previous step's result. Returns
    per-stage medians (ms) and the median of the per-frame totals."""
    per = {name: [] for name, _ in steps}
    totals = []
    for _ in range(n):
        value = None
        total = 0.0
        for name, fn in steps:
            t0 = time.perf_counter()
            value = fn(value)
            dt = time.perf_counter() - t0
            per[name].append(dt)
            total += dt
        totals.append(total)
    return {k: _median_ms(v) for k, v in per.items()}, _median_ms(totals)


def _rel_rmse(a, b, valid) -> float:
    return float(np.sqrt(np.mean((a[valid] - b[valid]) ** 2)) / np.sqrt(np.mean(b[valid] ** 2)))


def _flicker(maps, valid) -> float:
    """Mean over valid pixels of (std over time / mean over time) of the luminance."""
    lum = np.stack([luminance(m) for m in maps])[:, valid]
    mean = lum.mean(axis=0)
    ok = mean > 1e-6
    return float(np.mean(lum.std(axis=0)[ok] / mean[ok]))


def _load_panorama(path: Path) -> EnvMap:
    return _load_panorama_env(read_panorama(path, exact_ratio=True))


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def measure(frames: int = 200, envmaps: Path | None = None, panoramas: int | None = None,
            picture: Path | None = None) -> dict:
    """All the figures, as a JSON-ready dict (and the picture, if asked for).

    The steps run in this order (the Monte Carlo pipeline's random stream runs through them):
    the timings of each mode and stage, the accuracy on the panoramas, the flicker, the
    picture, the conversion."""
    started = time.perf_counter()
    bench = _Bench.make()
    timings = _timings(bench, frames)
    per_pano = _accuracy(bench, envmaps, panoramas)
    flicker = _flicker_runs(bench, frames)
    if picture is not None:
        _write_picture(picture, bench.fast, bench.mc, bench.frame, flicker["fast_maps"],
                       flicker["mc_maps"], bench.valid)
    conversion = _conversion(bench, frames)
    out = _figures(bench, timings, per_pano, flicker, conversion, frames)
    out["seconds"] = time.perf_counter() - started
    return out


@dataclass(frozen=True)
class _Bench:
    """What every step of `measure` runs on: the webcam, the three pipelines (the paper's
    Monte Carlo, the fast filter with the paper's extrapolation, camlight's default), the
    demo scene and its simulated frame."""

    cam: object
    paper: Settings
    fast: Pipeline
    default: Pipeline
    mc: Pipeline
    setup_ms: float
    valid: np.ndarray
    demo: EnvMap
    shot: object

    @property
    def frame(self) -> np.ndarray:
        return self.shot.linear

    @classmethod
    def make(cls) -> _Bench:
        from .demo import demo_panorama
        cam = default_webcam()
        # the paper's settings, its extrapolation included, so that both modes compute the
        # same integrals; camlight's default extrapolation (prior) is timed on its own below
        paper = Settings(filter="montecarlo", seed=1, extrapolation=Extrapolation("average"))
        t0 = time.perf_counter()
        fast = Pipeline(cam, Settings(extrapolation=Extrapolation("average")))
        setup_ms = (time.perf_counter() - t0) * 1e3
        default = Pipeline(cam, Settings())
        mc = Pipeline(cam, paper)
        _, valid = get_projection("angular").pixel_directions(64, 64)
        demo = _load_panorama_env(demo_panorama())
        shot = simulate_webcam(demo, cam)
        return cls(cam, paper, fast, default, mc, setup_ms, valid, demo, shot)


def _timings(bench: _Bench, frames: int) -> dict:
    """Median milliseconds of each mode, in total and per stage, and of the live paths
    (an 8-bit frame, a 4:2:0 video frame) against decoding the whole frame."""
    mc, fast, default, frame = bench.mc, bench.fast, bench.default, bench.frame
    _say(f"timing the Monte Carlo mode ({frames} frames)...")
    t = {"mc_total": _median_ms(_time(lambda: mc.process(frame), frames))}
    t["mc_stages"], _ = _stages([
        ("angular_map", lambda _: mc.project(frame)),
        ("filter", lambda p: (p, mc.filter_projected(p))),
        ("extrapolate_sh", lambda r: mc.estimate(*r, maps_only=True)),
    ], min(frames, 30))

    _say(f"timing the fast mode ({frames} frames)...")
    fast.process(frame)  # warm caches
    t["fast_total"] = _median_ms(_time(lambda: fast.process(frame), frames))
    t["maps_only"] = _median_ms(_time(lambda: fast.process(frame, maps_only=True), frames))
    default.process(frame)
    t["default_total"] = _median_ms(_time(lambda: default.process(frame), frames))
    t["default_maps_only"] = _median_ms(_time(lambda: default.process(frame, maps_only=True),
                                              frames))
    t.update(_live_path_timings(default, bench.shot.encoded, frames))
    t["fast_stages"], _ = _stages(_public_stages(fast, frame), frames)
    t["default_stages"], _ = _stages(_public_stages(default, frame), frames)
    return t


def _live_path_timings(default: Pipeline, codes: np.ndarray, frames: int) -> dict:
    """The live path: the 8-bit frame as a camera delivers it, decoded only where it is read,
    against decoding the whole frame first (what a source did before); and a video file's
    frame, planar 4:2:0 as decoded, converted to RGB only where it is read."""
    t = {}
    default.process(EncodedFrame(codes, "rgb"), maps_only=True)
    t["encoded_maps_only"] = _median_ms(_time(
        lambda: default.process(EncodedFrame(codes, "rgb"), maps_only=True), frames))
    t["full_decode"] = _median_ms(_time(lambda: EncodedFrame(codes, "rgb").linear, frames))
    h, w = codes.shape[:2]
    i420 = cv2.cvtColor(codes, cv2.COLOR_RGB2YUV_I420)
    planes = (i420[:h], i420[h:h + h // 4].reshape(h // 2, w // 2),
              i420[h + h // 4:].reshape(h // 2, w // 2))
    default.process(YUV420Frame(*planes), maps_only=True)
    t["yuv_maps_only"] = _median_ms(_time(
        lambda: default.process(YUV420Frame(*planes), maps_only=True), frames))
    t["yuv_full"] = _median_ms(_time(lambda: YUV420Frame(*planes).linear, frames))
    return t


def _public_stages(pipe: Pipeline, frame: np.ndarray) -> list:
    """The public stages of Pipeline.process, each on the previous one's result."""
    return [
        ("project", lambda _: pipe.project(frame)),
        ("filter", lambda p: (p, pipe.filter_projected(p))),
        ("fill_blend_sh", lambda r: pipe.estimate(*r, maps_only=True)),
        ("angular_map_600", lambda _: EnvMap(pipe.shown_angular(frame), "angular",
                                             known=pipe.known)),
    ]


def _accuracy(bench: _Bench, envmaps: Path | None, panoramas: int | None) -> dict:
    """Each panorama's relative RMSE of the fast and Monte Carlo maps against the exact
    reference (the folder's panoramas, or the demo scene)."""
    _say("accuracy against the exact reference...")
    folder = envmaps if envmaps is not None else _default_envmaps()
    paths = sorted(p for ext_ in ("*.exr", "*.hdr") for p in folder.glob(ext_)) if folder \
        else []
    if folder is not None and not paths:
        raise InputError(f"no .exr or .hdr panoramas in {folder}")
    if panoramas:
        paths = paths[:panoramas]
    per_pano = {}
    sources = [(p.name, lambda p=p: _load_panorama(p)) for p in paths] or \
        [("demo:pmndrs_apartment", lambda: bench.demo)]
    acc_rng = np.random.default_rng(7)
    mc, fast, valid = bench.mc, bench.fast, bench.valid
    for name, load in sources:
        sim = simulate_webcam(load(), bench.cam).linear
        ang, mask = mc.angular_map(sim)
        exact = exact_filter(EnvMap(ang, "angular"), 64, bench.paper.glossy_exponent,
                             known=mask)
        ref_d, ref_g = bench.paper.extrapolation.apply(exact, ang, mask)
        e_fast = fast.process(sim, maps_only=True)
        e_mc = mc.process(sim, rng=acc_rng, maps_only=True)
        per_pano[name] = {
            "fast_diffuse": _rel_rmse(e_fast.diffuse, ref_d, valid),
            "fast_glossy": _rel_rmse(e_fast.glossy, ref_g, valid),
            "mc_diffuse": _rel_rmse(e_mc.diffuse, ref_d, valid),
            "mc_glossy": _rel_rmse(e_mc.glossy, ref_g, valid),
        }
        _say(f"  {name}: fast {per_pano[name]['fast_diffuse']:.4%} / "
             f"{per_pano[name]['fast_glossy']:.4%}, Monte Carlo "
             f"{per_pano[name]['mc_diffuse']:.2%} / {per_pano[name]['mc_glossy']:.2%}")
    return per_pano


def _flicker_runs(bench: _Bench, frames: int) -> dict:
    """The diffuse maps of noisy frames of a static scene (and of one frame repeated), for
    the temporal flicker."""
    n_flicker = 30 if frames >= 30 else max(frames, 5)
    _say(f"temporal flicker ({n_flicker} noisy frames of a static scene)...")
    sim8 = simulate_webcam(bench.demo, bench.cam)
    noise_rng = np.random.default_rng(11)
    noisy = []
    for _ in range(n_flicker):
        enc = sim8.encoded / 255.0 + noise_rng.normal(0, 2 / 255, sim8.encoded.shape)
        noisy.append(decode_8bit(np.clip(np.round(enc * 255), 0, 255).astype(np.uint8)))
    fast, mc = bench.fast, bench.mc
    return {"n": n_flicker,
            "fast_maps": [fast.process(f, maps_only=True).diffuse for f in noisy],
            "mc_maps": [mc.process(f, maps_only=True).diffuse for f in noisy],
            "mc_static": [mc.process(noisy[0], maps_only=True).diffuse
                          for _ in range(n_flicker)],
            "fast_static": [fast.process(noisy[0], maps_only=True).diffuse for _ in range(3)]}


def _conversion(bench: _Bench, frames: int) -> dict:
    """Milliseconds of the angular -> lat-long conversion (RGB, RGBA), and skylibs' where it
    is installed."""
    _say("angular -> lat-long conversion, 600 x 600 -> 512 x 256...")
    fast = bench.fast
    angular = EnvMap(fast.shown_angular(bench.frame), "angular").data
    conv = resampler("angular", (600, 600), "latlong", 256)
    conv(angular)
    out = {"convert_ms": _median_ms(_time(lambda: conv(angular), frames))}
    rgba = np.ascontiguousarray(np.dstack([angular, fast.known.astype(np.float32)]))
    out["convert_rgba_ms"] = _median_ms(_time(lambda: conv(rgba), frames))
    out["skylibs_ms"] = None
    try:
        from envmap import EnvironmentMap  # skylibs
    except ImportError:
        _say("  skylibs is not installed (pip install camlight[bench]): not compared")
    else:
        sky = EnvironmentMap(angular.astype(np.float64), "angular")
        _time(lambda: sky.copy().convertTo("latlong", 256), 3)  # warm up, as camlight was
        out["skylibs_ms"] = _median_ms(_time(lambda: sky.copy().convertTo("latlong", 256),
                                             max(10, min(frames, 30))))
    return out


def _figures(bench: _Bench, t: dict, per_pano: dict, flicker: dict, conversion: dict,
             frames: int) -> dict:
    """measure's dict: the keys in the order `camlight bench --json` has always written."""
    valid = bench.valid
    convert_ms, skylibs_ms = conversion["convert_ms"], conversion["skylibs_ms"]
    fast_static = flicker["fast_static"]
    return {
        "mc_ms": t["mc_total"],
        "fast_ms": t["fast_total"],
        "fast_maps_only_ms": t["maps_only"],
        "default_maps_only_ms": t["default_maps_only"],
        "default_ms": t["default_total"],
        "default_extrapolation": str(bench.default.settings.extrapolation),
        "default_encoded_maps_only_ms": t["encoded_maps_only"],
        "full_frame_decode_ms": t["full_decode"],
        "default_yuv420_maps_only_ms": t["yuv_maps_only"],
        "full_frame_yuv420_decode_ms": t["yuv_full"],
        "speedup_vs_mc": t["mc_total"] / t["fast_total"],
        "speedup_maps_only_vs_mc": t["mc_total"] / t["maps_only"],
        "fast_rel_rmse_diffuse": max(v["fast_diffuse"] for v in per_pano.values()),
        "fast_rel_rmse_glossy": max(v["fast_glossy"] for v in per_pano.values()),
        "mc_rel_rmse_diffuse": max(v["mc_diffuse"] for v in per_pano.values()),
        "mc_rel_rmse_glossy": max(v["mc_glossy"] for v in per_pano.values()),
        "mc_rel_rmse_diffuse_median": float(np.median([v["mc_diffuse"]
                                                       for v in per_pano.values()])),
        "convert_ms": convert_ms,
        "convert_rgba_ms": conversion["convert_rgba_ms"],
        "skylibs_convert_ms": skylibs_ms,
        "convert_speedup_vs_skylibs": (skylibs_ms / convert_ms) if skylibs_ms else None,
        "flicker_frames": flicker["n"],
        "flicker_fast": _flicker(flicker["fast_maps"], valid),
        "flicker_mc": _flicker(flicker["mc_maps"], valid),
        "flicker_mc_identical_frames": _flicker(flicker["mc_static"], valid),
        "fast_identical_frames_bit_identical": all(np.array_equal(fast_static[0], m)
                                                   for m in fast_static),
        "stages_mc_ms": t["mc_stages"],
        "stages_fast_ms": t["fast_stages"],
        "stages_default_ms": t["default_stages"],
        "fast_setup_ms": bench.setup_ms,
        "fast_rank": bench.fast.operator.rank,
        "accuracy": per_pano,
        "accuracy_note": "relative RMSE of the final 64 x 64 maps (all valid pixels, RGB) "
                         "against the exact reference filter of the same angular map with "
                         "the same extrapolation; the worst panorama is reported",
        "frames": frames,
        "machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                    "load_average_1min": os.getloadavg()[0], "opencv": cv2.__version__,
                    "numpy": np.__version__},
        "seconds": None,
    }


def _write_picture(path, fast, mc, frame, fast_maps, mc_maps, valid) -> None:
    """The exact, fast and Monte Carlo maps of `frame` and the two filters' temporal flicker
    over `fast_maps` / `mc_maps` (std/mean of the luminance) as a picture
    (camlight.render.figures.filter_comparison)."""
    from ..colour import auto_exposure
    from ..io import write_png
    from ..render.figures import filter_comparison
    ang, mask = mc.angular_map(frame)
    exact = exact_filter(EnvMap(ang, "angular"), 64, mc.settings.glossy_exponent, known=mask)
    ref = mc.settings.extrapolation.apply(exact, ang, mask)
    e_fast = fast.process(frame, maps_only=True)
    e_mc = mc.process(frame, maps_only=True)
    flicker = []
    for maps in (fast_maps, mc_maps):
        lum = np.stack([luminance(x) for x in maps])
        flicker.append(lum.std(axis=0) / np.maximum(lum.mean(axis=0), 1e-6))
    write_png(path, filter_comparison(ref, (e_fast.diffuse, e_fast.glossy),
                                      (e_mc.diffuse, e_mc.glossy), flicker, valid,
                                      auto_exposure(ref[0][valid])))


def _load_panorama_env(env: EnvMap) -> EnvMap:
    if env.shape[1] > 1024:
        return EnvMap(cv2.resize(env.data, (1024, 512), interpolation=cv2.INTER_AREA))
    return env


def report(r: dict) -> str:
    """The figures as a text table, with the targets."""
    def mark(key, value, higher=False, percent=False):
        target = TARGETS.get(key)
        if target is None or value is None:
            return ""
        ok = value >= target if higher else value <= target
        shown = f"{target:.1%}" if percent else f"{target:g}"
        return f"  (target {'>=' if higher else '<='} {shown}: {'met' if ok else 'MISSED'})"

    lines = [
        f"camlight bench: {r['frames']} frames per mode, medians; load average "
        f"{r['machine']['load_average_1min']:.2f} on {r['machine']['cpus']} cores",
        "",
        f"(a) Monte Carlo, 50 samples      {r['mc_ms']:9.3f} ms/frame",
        f"(b) fast, with 600x600 angular   {r['fast_ms']:9.3f} ms/frame"
        f"{mark('fast_ms', r['fast_ms'])}",
        f"(c) fast, maps + SH only         {r['fast_maps_only_ms']:9.3f} ms/frame"
        f"{mark('fast_maps_only_ms', r['fast_maps_only_ms'])}",
        f"    speed-up (a)/(b)             {r['speedup_vs_mc']:9.1f} x"
        f"{mark('speedup_vs_mc', r['speedup_vs_mc'], True)}",
        f"    speed-up (a)/(c)             {r['speedup_maps_only_vs_mc']:9.1f} x",
        f"(d) fast, maps + SH, with camlight's default extrapolation "
        f"({r['default_extrapolation']}): {r['default_maps_only_ms']:.3f} ms/frame"
        f"{mark('default_maps_only_ms', r['default_maps_only_ms'])}; with 600x600 angular "
        f"{r['default_ms']:.3f} ms/frame",
        f"(e) (d) from the 8-bit frame, decoded only around the sample points (the live path): "
        f"{r['default_encoded_maps_only_ms']:.3f} ms/frame; decoding the whole 8-bit frame "
        f"alone costs {r['full_frame_decode_ms']:.3f} ms",
        f"(f) (d) from a 4:2:0 video frame, converted only around the sample points: "
        f"{r['default_yuv420_maps_only_ms']:.3f} ms/frame; converting and decoding the whole "
        f"frame alone costs {r['full_frame_yuv420_decode_ms']:.3f} ms",
        "",
        "stages, Monte Carlo: " + ", ".join(f"{k} {v:.3f}" for k, v in r["stages_mc_ms"].items()),
        "stages, fast:        " + ", ".join(f"{k} {v:.3f}" for k, v in
                                            r["stages_fast_ms"].items()),
        "stages, default:     " + ", ".join(f"{k} {v:.3f}" for k, v in
                                            r["stages_default_ms"].items()),
        f"fast operator: built in {r['fast_setup_ms']:.0f} ms, ranks {r['fast_rank']}",
        "",
        f"accuracy vs exact reference, worst of {len(r['accuracy'])} panoramas (rel. RMSE):",
        f"    fast  diffuse {r['fast_rel_rmse_diffuse']:.4%}"
        f"{mark('fast_rel_rmse_diffuse', r['fast_rel_rmse_diffuse'], percent=True)}",
        f"    fast  glossy  {r['fast_rel_rmse_glossy']:.4%}"
        f"{mark('fast_rel_rmse_glossy', r['fast_rel_rmse_glossy'], percent=True)}",
        f"    Monte Carlo diffuse {r['mc_rel_rmse_diffuse']:.2%} (median "
        f"{r['mc_rel_rmse_diffuse_median']:.2%}), glossy {r['mc_rel_rmse_glossy']:.2%}",
        "",
        f"flicker (std/mean over {r['flicker_frames']} noisy frames): fast "
        f"{r['flicker_fast']:.5f}, Monte Carlo {r['flicker_mc']:.5f} (identical frames: fast bit-identical "
        f"{r['fast_identical_frames_bit_identical']}, Monte Carlo "
        f"{r['flicker_mc_identical_frames']:.5f})",
        "",
        f"angular 600x600 -> lat-long 512x256: camlight {r['convert_ms']:.3f} ms (RGB + known "
        f"mask as RGBA {r['convert_rgba_ms']:.3f} ms), skylibs "
        + (f"{r['skylibs_convert_ms']:.2f} ms, ratio {r['convert_speedup_vs_skylibs']:.0f} x"
           f"{mark('convert_speedup_vs_skylibs', r['convert_speedup_vs_skylibs'], True)}"
           if r["skylibs_convert_ms"] else "not installed"),
        f"total {r['seconds']:.1f} s",
    ]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    envmaps = Path(args.envmaps) if args.envmaps else None
    if envmaps is not None and not envmaps.is_dir():
        raise InputError(f"--envmaps: {envmaps} is not a folder")
    picture = Path(args.picture) if args.picture else None
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        picture = picture or Path(args.out) / "bench.png"
    results = measure(args.frames, envmaps, args.panoramas, picture)
    print(report(results), file=sys.stderr if args.json == "-" else sys.stdout)
    from ..io import write_json
    if args.json == "-":
        from . import write_json_stdout
        write_json_stdout(results)
    elif args.json:
        write_json(args.json, results)
    if args.out:
        write_json(Path(args.out) / "bench.json", results)
        print(f"wrote {Path(args.out) / 'bench.json'} and {picture}", file=sys.stderr)
    return 0
