"""The examples in the public modules' docstrings run as tests (numpydoc "Examples")."""

from __future__ import annotations

import doctest
import importlib

import pytest

#: modules whose docstrings carry examples (each must have at least one)
MODULES = ["camlight.colour", "camlight.sh", "camlight.camera.fov", "camlight.camera.webcam",
           "camlight.projections",
           "camlight.pipeline", "camlight._cache", "camlight.sampling", "camlight.coverage",
           "camlight.merge.curve", "camlight.merge.trust", "camlight.merge.ev",
           "camlight.bracket_eval", "camlight.dataset",
           "camlight.room.accumulate", "camlight.room.highlights", "camlight.room._clipped",
           "camlight.room._rotations", "camlight.room._photometric", "camlight.room.roommap",
           "camlight.room.sweep", "camlight.room.sweep_result",
           "camlight.render.meshes", "camlight.render.sphere", "camlight.room.capture",
           "camlight.serve.messages", "camlight.errors", "camlight.capture",
           "camlight.white_balance", "camlight.extrapolation.base",
           "camlight.extrapolation.options",
           "camlight.filtering", "camlight.filtering.kernels",
           "camlight.filtering.quadrature",
           "camlight.smoothing", "camlight.threads", "camlight.export.babylon_env",
           "camlight.export.gltf_ibl", "camlight.response"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed"
