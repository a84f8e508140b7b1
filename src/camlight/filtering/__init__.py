"""Filters: from an angular map and its known mask to P and alpha of the diffuse and glossy
lobes (docs/filtering.md). One registry; the error lists the valid names."""

from __future__ import annotations

from typing import Literal

from .._checks import choose
from ._base import FilterResult
from .fast import FastFilter
from .montecarlo import MonteCarloFilter
from .reference import ReferenceFilter, exact_filter, exact_maps

__all__ = [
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

FilterName = Literal["fast", "montecarlo", "reference"]

#: fast: exact and noise-free, precomputed (the default); montecarlo: the paper's, noisy;
#: reference: brute-force quadrature, slow (the oracle)
FILTERS = {"fast": FastFilter, "montecarlo": MonteCarloFilter, "reference": ReferenceFilter}


def make_filter(name: str, **kwargs):
    """Build the filter registered under `name` with its settings.

    Parameters
    ----------
    name : one of `FILTERS`: ``fast``, ``montecarlo``, ``reference``.
    **kwargs : the filter's settings (``output_size``, ``samples``, ``glossy_exponent``; the
        fast one also ``block``, ``tolerance``).

    Returns
    -------
    FastFilter, MonteCarloFilter or ReferenceFilter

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
