"""Every picture camlight draws for a person to look at, one package: the evaluation's figures,
the estimate folder's sheet, the training set's contact sheet, and the other commands' pictures.

The maths modules compute; this package draws what they computed (OpenCV's resizing, text and
shapes on uint8 RGB arrays) and none of them imports it. The pictures, and who writes them:

- `panorama_figure`: one panorama's estimates against the truth (`camlight eval`);
- `sweep_figure`: the room capture's rows above it (`camlight eval --sweep`);
- `sweep_methods_figure`: the sweep evaluation's configs as bars, LDR against bracketed
  sweeps, leave-one-out against the by-source split (docs/room-capture.md);
- `bracket_figure` / `false_colour`: frames in false-colour luminance (`camlight eval
  --bracket`, `camlight merge-hdr`);
- `make_sheet`: the paper's Figure 1, an estimate folder's sheet.png (camlight.outputs, for
  `convert`, `demo` and `live`);
- `preview_sheet`: samples of a training set (`camlight batch dataset`);
- `spheres_picture`: two spheres lit by combined maps (`camlight combine --spheres`);
- `lights_preview`: a map with its median-cut and dominant lights (`camlight lights`);
- `response_plot`: a camera's response curve (`camlight calibrate-response`);
- `calibration_figure`: a camera calibration's corners and residuals (`camlight
  calibrate-camera`);
- `filter_comparison`: the filters' maps and flicker (`camlight bench --picture`);
- `camera_effects_figure`: a simulated webcam frame without and with its defects
  (docs/room-capture.md, benchmarks/bench_sweep_registration.py --picture).

Every picture is (H, W, 3) uint8 RGB (sRGB encoded where it shows radiance). Labels on a
picture are `camlight.render.labels`'s; black text on a picture's own white cells is drawn here.
Nothing here needs the ``gl`` extra (the spheres are `camlight.render.sphere`'s, in numpy).

One kind of picture a module, every name re-exported here: evaluation.py (panorama, sweep,
sweep methods, bracket, false colour), sheets.py (the sheet, the contact sheet, spheres,
lights), instruments.py (response curves, calibration, filter comparison, camera effects);
_drawing.py the text they share.
"""

from .evaluation import (bracket_figure, false_colour, panorama_figure, sweep_figure,
                         sweep_methods_figure)
from .instruments import (calibration_figure, camera_effects_figure, filter_comparison,
                          response_curves_figure, response_plot)
from .sheets import SHEET_LABELS, lights_preview, make_sheet, preview_sheet, spheres_picture

__all__ = ["SHEET_LABELS", "bracket_figure", "calibration_figure", "camera_effects_figure",
           "response_curves_figure",
           "false_colour", "filter_comparison",
           "lights_preview", "make_sheet", "panorama_figure", "preview_sheet", "response_plot",
           "spheres_picture", "sweep_figure", "sweep_methods_figure"]
