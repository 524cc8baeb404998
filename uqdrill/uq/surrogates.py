"""The surrogate toolkit of the UQ stage, for the stages above it (maps, calibration, advice).

`uqdrill.uq.propagate` and `uqdrill.uq.fit_surrogate` are what a user calls; the stages built
on them (the stability map, the calibration's summary surrogate) need the pieces themselves,
and take them from here so that they answer with the same code:

- the regime-split surrogates over the unit cube (`RegimeClassifier`, `ScalarSurrogate`,
  `QuantileSurrogate`), their kernel (`gp_kernel`) and the one fitting rule of a regime
  classifier (`fit_regime_classifier`);
- the quadrature of an input law over a database's box and the probability of a regime
  (`law_nodes`, `half_nodes`, `regime_probability`, `classifier_latents`);
- the fast evaluation of fitted Gaussian processes on many points (`gp_means`, `gp_mean_std`),
  and a fitted GP as plain arrays (`PlainGP`, `plainify`: scikit-learn's numbers without
  importing it, what the caches of fitted surrogates hold);
- what identifies a database's samples in the caches of fitted surrogates (`database_key`);
- a database's shipped pre-fit (`prefit_kernels`, `note_prefit`: the kernels of a fit read
  from, or noted for, ``<database>.fit.json``, `uqdrill.uq._prefit`);
- designed slices of a database (`find_slice`, `MIN_SLICE`);
- the scalar QoIs a database answers (`SCALAR_QOIS`, name -> unit).
"""

from uqdrill.uq._fastgp import gp_mean_std, gp_means
from uqdrill.uq._nd import (
    SCALAR_QOIS,
    QuantileSurrogate,
    RegimeClassifier,
    ScalarSurrogate,
)
from uqdrill.uq._nd import _gp_kernel as gp_kernel
from uqdrill.uq._plaingp import PlainGP, plainify
from uqdrill.uq._prefit import note as note_prefit
from uqdrill.uq._prefit import stored_kernels as prefit_kernels
from uqdrill.uq._propagate_nd import database_key, fit_regime_classifier
from uqdrill.uq._quadrature import classifier_latents, half_nodes, law_nodes, regime_probability
from uqdrill.uq._samples import MIN_SLICE, find_slice

__all__ = [
    "MIN_SLICE",
    "PlainGP",
    "SCALAR_QOIS",
    "QuantileSurrogate",
    "RegimeClassifier",
    "ScalarSurrogate",
    "classifier_latents",
    "database_key",
    "find_slice",
    "fit_regime_classifier",
    "gp_kernel",
    "gp_mean_std",
    "gp_means",
    "half_nodes",
    "law_nodes",
    "note_prefit",
    "plainify",
    "prefit_kernels",
    "regime_probability",
]
