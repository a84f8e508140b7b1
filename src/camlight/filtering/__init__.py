"""Filters: from an angular map and its known mask to P and alpha of the diffuse and glossy
lobes (docs/filtering.md). One registry; the error lists the valid names."""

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

#: fast: exact and noise-free, precomputed (the default); montecarlo: the paper's, noisy;
#: reference: brute-force quadrature, slow (the oracle); exact: the lobe integrals over 5 x 5
#: pixel blocks (the evaluation's own, deterministic)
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
