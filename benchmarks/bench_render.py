"""Frames per second of the GPU renderer: the 40,960-triangle built-in knot at 512x512.

    python benchmarks/bench_render.py [--frames 100] [--size 512] [--samples 0] [--with-pipeline]

Times each frame (draw + read back of the RGB picture; and draw alone, finished with glFinish),
in one process, after warm-up frames; prints the median. `--with-pipeline` also runs a live
loop's work per frame: the paper's pipeline (Monte Carlo mode, 800x600 simulated webcam frame ->
64x64 maps), the maps' upload, and the render, and prints that loop's fps.
On a machine without a GPU this measures Mesa's llvmpipe (the renderer string is printed).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from camlight.render.gl import Material, Renderer  # noqa: E402
from camlight.render.meshes import builtin_mesh  # noqa: E402


def _maps(n: int = 64):
    from camlight.projections import get_projection
    d, valid = get_projection("angular").pixel_directions(n, n)
    lamp = np.repeat(np.maximum(d @ np.array([0.6, 0.6, 0.5]), 0.0)[..., None], 3, axis=-1)
    diffuse = (0.8 * lamp + 0.1).astype(np.float32)
    glossy = (lamp ** 32 + 0.1).astype(np.float32)
    diffuse[~valid] = glossy[~valid] = 0
    return diffuse, glossy


def _median_fps(times):
    return 1.0 / statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--warmup", type=int, default=5)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--samples", type=int, default=0, help="MSAA samples (0 = off)")
    parser.add_argument("--mesh", default="knot")
    parser.add_argument("--with-pipeline", action="store_true")
    args = parser.parse_args()

    mesh = builtin_mesh(args.mesh)
    renderer = Renderer(args.size, args.size, samples=args.samples)
    renderer.set_mesh(mesh)
    renderer.set_maps(*_maps())
    material = Material(albedo=(0.75, 0.55, 0.4), f0=0.05)
    info = renderer.ctx.info
    print(f"renderer: {info['GL_RENDERER']} ({info['GL_VERSION']})")
    print(f"mesh: builtin:{args.mesh}, {mesh.triangle_count} triangles; "
          f"{args.size}x{args.size}, MSAA {args.samples or 'off'}; {args.frames} frames")

    full, draw = [], []
    for i in range(args.warmup + args.frames):
        yaw = 2 * math.pi * i / 120
        t0 = time.perf_counter()
        renderer.render(yaw, 0.2, material=material, exposure=2.0, tonemap="aces")
        t1 = time.perf_counter()
        renderer.draw_picture(yaw, 0.2, material=material, exposure=2.0, tonemap="aces")
        renderer.ctx.finish()
        t2 = time.perf_counter()
        if i >= args.warmup:
            full.append(t1 - t0)
            draw.append(t2 - t1)
    print(f"render + read back: {_median_fps(full):6.1f} fps (median {1e3 * statistics.median(full):.1f} ms)")
    print(f"draw only:          {_median_fps(draw):6.1f} fps (median {1e3 * statistics.median(draw):.1f} ms)")

    if args.with_pipeline:
        from camlight.capture import default_webcam, simulate_webcam
        from camlight.envmap import EnvMap
        from camlight.io import read_hdr_image
        from camlight.pipeline import Pipeline, Settings

        root = Path(__file__).resolve().parents[1]
        pano = EnvMap(read_hdr_image(root / "src/camlight/data/pmndrs_apartment.exr"), "latlong")
        camera = default_webcam()
        frame = simulate_webcam(pano, camera, rng=np.random.default_rng(0)).linear
        pipeline = Pipeline(camera, Settings(seed=0))
        rng = np.random.default_rng(1)
        loop, pipe = [], []
        for i in range(args.warmup + args.frames // 2):
            t0 = time.perf_counter()
            estimate = pipeline.process(frame, rng=rng)
            t1 = time.perf_counter()
            renderer.update_maps(estimate.diffuse, estimate.glossy)
            renderer.render(2 * math.pi * i / 120, 0.2, material=material, exposure=2.0,
                            tonemap="aces")
            t2 = time.perf_counter()
            if i >= args.warmup:
                loop.append(t2 - t0)
                pipe.append(t1 - t0)
        print(f"pipeline alone:     {_median_fps(pipe):6.1f} fps (median {1e3 * statistics.median(pipe):.1f} ms)")
        print(f"pipeline + render:  {_median_fps(loop):6.1f} fps (median {1e3 * statistics.median(loop):.1f} ms)")
    renderer.release()


if __name__ == "__main__":
    main()
