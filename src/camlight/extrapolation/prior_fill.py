"""The ``prior`` fill (camlight's default): X from the order-2 SH luminance the learned
`LightingPrior` predicts from the frame's seen samples, coloured by their mean chromaticity.
"""

from __future__ import annotations

import numpy as np

from .._checks import expect_type
from ..sh import sh_basis
from .base import Fill, register_fill
from .options import FillOption
from ._lobes import _on_maps
from .prior import LightingPrior, PRIOR_FLOOR, sample_features, shipped_prior

__all__ = [
    "PriorFill",
]


def _check_prior(model: "LightingPrior | None") -> "LightingPrior | None":
    """The ``prior`` option: a LightingPrior, or None (the shipped one, loaded when used)."""
    return None if model is None else expect_type(model, LightingPrior, "prior")


@register_fill
class PriorFill(Fill):
    """camlight's default: F an order-2 SH expansion predicted by the learned LightingPrior
    from the frame's features (:func:`sample_features`); X(d) its analytic lobe integral.

    Parameters
    ----------
    prior : the model (`LightingPrior`); None uses the shipped one (`shipped_prior`): the
        fill's one option, kept out of an Extrapolation's equality and repr.

    Raises
    ------
    UsageError
        If `prior` is neither a LightingPrior nor None.
    """

    name = "prior"
    #: the model, kept out of the spec's equality and repr (a large object)
    options = (FillOption("prior", None, _check_prior, compare=False),)

    def __init__(self, prior: "LightingPrior | None" = None):
        self.prior = _check_prior(prior)

    def values(self, seen, filtered):
        """X(d), the analytic lobe integrals of the predicted SH fill F, at least
        `PRIOR_FLOOR` times the seen mean per channel.

        Parameters
        ----------
        seen, filtered : as in `Fill.values` (`filtered` unused).

        Returns
        -------
        x_diffuse, x_glossy : (N, N, 3) float32 linear RGB angular maps (outside the disk
            the floor; the blend's P and alpha are 0 there).
        """
        geo = seen.geometry
        n = geo.output_size
        prior = self.prior if self.prior is not None else LightingPrior.shipped()
        features = sample_features(seen)
        coeffs = prior.coefficients(*features)  # (9, 3) radiance SH of F
        # an order-2 expansion rings below 0 opposite a bright region: no fill is darker
        # than PRIOR_FLOOR x the seen mean (0.1-0.2 measured best, leave-one-out)
        floor = np.maximum(PRIOR_FLOOR * features[1], 0.0).astype(np.float32)
        return _on_maps("sh", coeffs, n, geo.glossy_exponent, floor)

    def radiance(self, seen, filtered, dirs):
        """F at `dirs`: the predicted order-2 SH, at least `PRIOR_FLOOR` times the seen mean
        (floored as `values` floors X).

        Parameters
        ----------
        seen, filtered, dirs : as in `Fill.radiance` (`filtered` unused).

        Returns
        -------
        (K, 3) float32 linear RGB.
        """
        prior = self.prior if self.prior is not None else shipped_prior()
        features = sample_features(seen)
        coeffs = prior.coefficients(*features)  # (9, 3) radiance SH of F
        floor = np.maximum(PRIOR_FLOOR * np.asarray(features[1]), 0.0).astype(np.float32)
        return np.maximum(sh_basis(dirs) @ coeffs, floor).astype(np.float32)
