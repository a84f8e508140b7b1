"""camlight: an ordinary webcam as a live light probe.

Each frame is mapped onto a virtual mirror ball (an angular environment map), the directions the
camera cannot see are extrapolated, and the result is filtered into the diffuse and glossy maps
and spherical harmonics that a renderer needs. Conventions: docs/conventions.md.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from ._version import __version__
from .errors import CamlightError, InputError, UsageError

__all__ = ["Camera", "CamlightError", "EnvMap", "Estimate", "InputError", "Pipeline",
           "Settings", "UsageError", "__version__"]

#: the public names that live in heavier modules, imported when first asked for (PEP 562), so
#: that `import camlight` (and `camlight --version`) does not load numpy and OpenCV
_LAZY = {"Camera": "camera", "EnvMap": "envmap", "Estimate": "pipeline", "Pipeline": "pipeline",
         "Settings": "pipeline"}

if TYPE_CHECKING:  # pragma: no cover
    from .camera import Camera
    from .envmap import EnvMap
    from .pipeline import Estimate, Pipeline, Settings


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'camlight' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
