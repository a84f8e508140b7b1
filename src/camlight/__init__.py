"""camlight: an ordinary webcam as a live light probe.

Each frame is mapped onto a virtual mirror ball (an angular environment map), the directions the
camera cannot see are extrapolated, and the result is filtered into the diffuse and glossy maps
and spherical harmonics that a renderer needs. Conventions: docs/conventions.md.
"""

from __future__ import annotations

from .camera import Camera
from .envmap import EnvMap
from .errors import CamlightError, InputError, UsageError
from .pipeline import Estimate, Pipeline, Settings

__all__ = ["Camera", "CamlightError", "EnvMap", "Estimate", "InputError", "Pipeline",
           "Settings", "UsageError", "__version__"]

__version__ = "0.1.0"
