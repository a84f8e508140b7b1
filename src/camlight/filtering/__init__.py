"""Filters: from an angular map and its known mask to P and alpha of the diffuse and glossy
lobes (docs/filtering.md). One registry; the error lists the valid names.

"Exact" names one quantity: the lobe integrals of a map summed over every one of its pixels
(each a point light of its solid angle), the brute-force reference. The functions that filter
a map without noise, and how each relates to it (docs/layout.md, "What each filter computes"):

================================  ==========================================================
``exact_filter``                  the brute-force reference, and its owner: P and alpha over
(reference.py)                    every known pixel of any projection (the mask respected),
                                  float32 within 512-pixel chunks, float64 across; alpha by
                                  the analytic lobe norm, 0 where every pixel is known
``exact_maps`` (reference.py)     ``exact_filter`` with every pixel known (the mask ignored):
                                  D(n) and G(r); an alias, the same bits
``ReferenceFilter``               ``exact_filter`` on the pipeline's angular map and mask,
(``reference``)                   behind the registry; the same bits
``evaluation.exact_lobe_maps``    the same D and G as ``exact_maps`` for lat-long maps, as a
(``TruthOperator``)               dense float32 matrix per map shape (cached; many maps at
                                  once; a yaw by rolling columns): within float32 rounding
                                  of it, not its bits, so kept apart (tests/test_evaluation.py)
``ExactFilter`` (``exact``)       exact over pixel blocks: the same sums over b x b blocks of
                                  an angular map (5: within 0.5 % of the reference at 600);
                                  alpha by the blocks' own lobe total; the evaluation's filter
``FastFilter`` (``fast``)         noise-free, precomputed: the reference's quadrature over
                                  the camera's sample points, by cells and a low-rank
                                  operator (docs/filtering.md: 0.06 % RMS of it at worst)
``MonteCarloFilter``              the paper's estimator (section 4): noisy on purpose
(``montecarlo``)
================================  ==========================================================
"""

from __future__ import annotations

from typing import Literal

from .._checks import choose
from ._base import FilterResult
from .exact import ExactFilter
from .fast import FastFilter
from .montecarlo import MonteCarloFilter
from .reference import ReferenceFilter, exact_filter, exact_maps

__all__ = [
    "ExactFilter",
    "FILTERS",
    "FastFilter",
    "FilterName",
    "FilterResult",
    "MonteCarloFilter",
    "ReferenceFilter",
    "exact_filter",
    "exact_maps",
    "make_filter",
]

FilterName = Literal["exact", "fast", "montecarlo", "reference"]

#: fast: noise-free, precomputed (the default); montecarlo: the paper's, noisy; reference: the
#: brute-force quadrature over every pixel, slow (the oracle); exact: exact over 5 x 5 pixel
#: blocks (the evaluation's own, deterministic). The names stay: the command line and files
#: use them (the module docstring says what each computes)
FILTERS = {"exact": ExactFilter, "fast": FastFilter, "montecarlo": MonteCarloFilter,
           "reference": ReferenceFilter}


def make_filter(name: str, **kwargs):
    """Build the filter registered under `name` with its settings.

    Parameters
    ----------
    name : one of `FILTERS`: ``exact``, ``fast``, ``montecarlo``, ``reference``.
    **kwargs : the filter's settings (``output_size``, ``samples``, ``glossy_exponent``; the
        fast one also ``block``, ``tolerance``).

    Returns
    -------
    ExactFilter, FastFilter, MonteCarloFilter or ReferenceFilter

    Raises
    ------
    UsageError
        If `name` is not registered (the message lists the valid names).

    Examples
    --------
    >>> from camlight.filtering import make_filter
    >>> make_filter("montecarlo", output_size=32).output_size
    32
    """
    return FILTERS[choose(name, FILTERS, "filter")](**kwargs)
