"""The `camlight eval --bracket` rows (camlight.bracket_eval): a table, pictures, JSON."""

from __future__ import annotations

from pathlib import Path

from ..bracket_eval import evaluate_bracket
from ..io import write_png
from ..render.figures import bracket_figure

__all__ = ["bracket_table", "run_bracket"]


def bracket_table(result) -> str:
    lines = ["| panorama | config | seen | seen median rel. error | brightest light's power "
             "| darkest clips it | diffuse rel-RMSE | glossy rel-RMSE | dominant light "
             "intensity (angle) |", "|---|---|---|---|---|---|---|---|---|"]
    for r in result.rows:
        lines.append(f"| {r['panorama']} | {r['config']} | {100 * r['seen_fraction']:.1f}% "
                     f"| {100 * r['seen_median_rel_error']:.2f}% "
                     f"| {100 * r['light_power_fraction']:.1f}% "
                     f"| {'yes' if r['darkest_clips_light'] else 'no'} "
                     f"| {r['rel_rmse_diffuse']:.3f} | {r['rel_rmse_glossy']:.3f} "
                     f"| {100 * r['dominant_intensity_error']:+.1f}% "
                     f"({r['dominant_angle_deg']:.0f} deg) |")
    return "\n".join(lines)


def run_bracket(files, brackets, settings, truth_rows: int, out_dir: Path | None,
                progress_type) -> dict:
    """Evaluate the brackets, print the table, write a picture per panorama into `out_dir`;
    returns the JSON part."""
    result = evaluate_bracket(files, brackets, settings=settings, truth_rows=truth_rows,
                              keep_frames=out_dir is not None, progress=progress_type("bracket"))
    print("\nexposure brackets: the webcam looks at each panorama's brightest region; errors "
          "in absolute scale (EV 0 units)")
    print(bracket_table(result))
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        last = result.labels[-1]
        for name, frames in result.frames.items():
            write_png(out_dir / f"{name}_bracket.png",
                      bracket_figure(frames["truth"], frames["ldr"], frames[last],
                                     labels=("truth (unclipped)", "8-bit LDR (EV 0)",
                                             f"merged, {last}")))
        print(f"wrote {len(result.frames)} bracket pictures to {out_dir}")
    return {"labels": result.labels, "summary": result.summary(), "rows": result.rows}
