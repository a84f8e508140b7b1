"""Room capture (docs/room-capture.md): sweep the webcam once around the room, keep a
full-sphere HDR map of it, and light live from it.

- `registration`: each frame's rotation from the frames alone (keyframes, loop closure).
- `accumulate`: the lat-long radiance map, merged with camlight.merge despite auto exposure.
- `capture`: a sweep in, a `RoomMap` out (`capture_room`); `roommap`: its files.
- `fill`: the live window plus the room, the pipeline's ``room`` fill (`RoomMapFill`);
  `register`: the live camera's rotation against the room (`--register`).
- `sweep`, `evaluation`: the simulated sweep of the evaluation and `camlight eval --sweep`.
"""

from .accumulate import RoomAccumulator, coverage_figures
from .capture import CaptureProgress, capture_room
from .fill import RoomMapFill
from .registration import RegistrationOptions, RotationTracker
from .roommap import RoomMap
from .sweep import SweepPath, simulate_sweep

__all__ = ["CaptureProgress", "RegistrationOptions", "RoomAccumulator", "RoomMapFill", "RoomMap",
           "RotationTracker", "SweepPath", "capture_room", "coverage_figures", "simulate_sweep"]
