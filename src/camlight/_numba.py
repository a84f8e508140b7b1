"""numba where installed (the ``fast`` extra): the one place that decides whether camlight
compiles a pass, for the merges (`camlight.merge`) and envmap's cube pull. Without numba, or
with CAMLIGHT_NO_NUMBA set (to anything but "" or "0"), there is no compiled pass and the
callers run their numpy / OpenCV path."""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["compile_pass", "numba_or_none"]


def numba_or_none():
    """The numba module, or None without it or with CAMLIGHT_NO_NUMBA set.

    Returns
    -------
    module or None : ``numba``.
    """
    import os

    if os.environ.get("CAMLIGHT_NO_NUMBA", "") not in ("", "0"):
        return None
    try:
        import numba
    except ImportError:
        return None
    return numba


def compile_pass(function: Callable, *, parallel: bool, prange_name: str) -> Callable | None:
    """`function` compiled by numba (nogil, no bounds checks, numpy's error model, cached on
    disk by numba; compiled on its first call), or None where `numba_or_none` is None.

    Parameters
    ----------
    function : a plain-Python pass whose loops numba can compile.
    parallel : bool, compile with numba's parallel loops.
    prange_name : str, the name the function's module gives its parallel range (``range`` in
        plain Python): set to ``numba.prange`` in that module before compiling.

    Returns
    -------
    callable or None : the compiled pass.
    """
    numba = numba_or_none()
    if numba is None:
        return None
    function.__globals__[prange_name] = numba.prange
    return numba.njit(cache=True, nogil=True, boundscheck=False, error_model="numpy",
                      parallel=parallel)(function)
