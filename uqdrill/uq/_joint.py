"""Joint input laws of several uncertain parameters: marginals and a Gaussian copula.

A marginal may be a univariate chaospy law, a frozen ``scipy.stats`` law, or a law built from
samples (`law_from_samples`: a bounded kernel density, or the best of a few fitted families).
Dependence is a Gaussian copula given by the correlation matrix of the normal scores (or a
Spearman rank-correlation matrix, converted exactly). The vocabulary is scipy.stats's: ``rvs``,
``ppf``, ``pdf``, ``random_state``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special, stats

from uqdrill._types import Law

__all__ = [
    "EmpiricalLaw",
    "FitReport",
    "JointLaw",
    "as_marginal",
    "describe_marginal",
    "law_from_samples",
]

#: Families tried by ``law_from_samples(..., method="fit")`` (scipy.stats names).
FIT_FAMILIES = ("norm", "lognorm", "gamma", "weibull_min", "truncnorm")
#: Fewest samples a law can be built from.
MIN_SAMPLES = 5
_GRID = 4097  # tabulation points of an empirical law


class _Marginal:
    """Adapter giving every marginal the same small interface (cdf, ppf, pdf, support)."""

    def __init__(self, law: Any, name: str) -> None:
        self.law = law
        self.name = name
        # the law's own functions, or chaospy's reshaped to their argument
        self._cdf: Callable[[NDArray[np.float64]], ArrayLike]
        self._ppf: Callable[[NDArray[np.float64]], ArrayLike]
        self._pdf: Callable[[NDArray[np.float64]], ArrayLike]
        if _is_chaospy(law):
            if len(law) != 1:
                raise ValueError(f"the marginal of {name!r} must be univariate, got {law!r}")
            lo, hi = float(np.ravel(law.lower)[0]), float(np.ravel(law.upper)[0])
            self._cdf = lambda x: np.asarray(law.cdf(x), dtype=float).reshape(np.shape(x))
            self._ppf = lambda u: np.asarray(law.inv(u), dtype=float).reshape(np.shape(u))
            self._pdf = lambda x: np.asarray(law.pdf(x), dtype=float).reshape(np.shape(x))
        elif hasattr(law, "ppf") and hasattr(law, "cdf") and hasattr(law, "pdf"):
            lo, hi = (float(v) for v in law.support())
            self._cdf, self._ppf, self._pdf = law.cdf, law.ppf, law.pdf
        else:
            raise TypeError(
                f"the marginal of {name!r} must be a chaospy law, a frozen scipy.stats law, an "
                f"EmpiricalLaw or an array of samples, got {type(law).__name__}"
            )
        self.support = (lo, hi)

    def cdf(self, x: ArrayLike) -> NDArray[np.float64]:
        return np.clip(np.asarray(self._cdf(np.asarray(x, dtype=float)), dtype=np.float64), 0, 1)

    def ppf(self, u: ArrayLike) -> NDArray[np.float64]:
        return np.asarray(self._ppf(np.asarray(u, dtype=float)), dtype=np.float64)

    def pdf(self, x: ArrayLike) -> NDArray[np.float64]:
        return np.asarray(self._pdf(np.asarray(x, dtype=float)), dtype=np.float64)


def _is_chaospy(law: Any) -> bool:
    try:
        import chaospy
    except ImportError:  # pragma: no cover - chaospy is a dependency
        return False
    return isinstance(law, chaospy.Distribution)


@dataclass(frozen=True)
class EmpiricalLaw:
    """A law built from samples: a Gaussian kernel density reflected at finite bounds.

    Reflection keeps all the mass inside ``[lower, upper]`` (a friction coefficient measured
    positive stays positive). The density is tabulated on a fine grid; the CDF is its running
    integral and the quantile function its inverse, so ``ppf(cdf(x)) = x`` to the grid's
    resolution.

    Attributes
    ----------
    samples : ndarray, shape (m,)
        The data.
    lower, upper : float
        Support (finite).
    bandwidth : float
        Kernel standard deviation (Scott's rule unless given).
    """

    samples: NDArray[np.float64]
    lower: float
    upper: float
    bandwidth: float
    _x: NDArray[np.float64] = field(repr=False, compare=False)
    _pdf: NDArray[np.float64] = field(repr=False, compare=False)
    _cdf: NDArray[np.float64] = field(repr=False, compare=False)

    @classmethod
    def from_samples(
        cls,
        samples: ArrayLike,
        *,
        lower: float | None = None,
        upper: float | None = None,
        bandwidth: float | None = None,
    ) -> EmpiricalLaw:
        """Build the law; default bounds: 3 bandwidths beyond the data, and 0 below for
        non-negative data (never below 0 for a quantity measured non-negative)."""
        x = _samples(samples)
        h = float(bandwidth) if bandwidth is not None else _scott(x)
        if not (math.isfinite(h) and h > 0):
            raise ValueError(f"bandwidth must be finite and > 0, got {h!r}")
        lo = float(x.min() - 3 * h) if lower is None else float(lower)
        if lower is None and x.min() >= 0.0:
            lo = max(lo, 0.0)
        hi = float(x.max() + 3 * h) if upper is None else float(upper)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"bounds must be finite with lower < upper, got [{lo!r}, {hi!r}]")
        if x.min() < lo or x.max() > hi:
            raise ValueError(
                f"samples lie outside the bounds [{lo:g}, {hi:g}] (min {x.min():g}, "
                f"max {x.max():g}); widen the bounds or check the data"
            )
        grid = np.linspace(lo, hi, _GRID)
        dens = np.zeros_like(grid)
        for centre in (x, 2 * lo - x, 2 * hi - x):  # the data and its two mirror images
            dens += stats.norm.pdf((grid[:, None] - centre[None, :]) / h).sum(axis=1)
        dens /= x.size * h
        cdf = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(grid))])
        dens /= cdf[-1]
        cdf /= cdf[-1]
        return cls(x, lo, hi, h, grid, dens, cdf)

    def support(self) -> tuple[float, float]:
        return self.lower, self.upper

    def pdf(self, x: ArrayLike) -> NDArray[np.float64]:
        return np.interp(np.asarray(x, dtype=np.float64), self._x, self._pdf, left=0.0, right=0.0)

    def cdf(self, x: ArrayLike) -> NDArray[np.float64]:
        return np.interp(np.asarray(x, dtype=np.float64), self._x, self._cdf, left=0.0, right=1.0)

    def ppf(self, u: ArrayLike) -> NDArray[np.float64]:
        p = np.asarray(u, dtype=np.float64)
        # the CDF is strictly increasing where the density is positive; flat tails are cut
        keep: NDArray[np.bool_] = np.concatenate([[True], np.diff(self._cdf) > 0])
        return np.interp(p, self._cdf[keep], self._x[keep])

    def mean(self) -> float:
        return float(np.trapezoid(self._x * self._pdf, self._x))

    def var(self) -> float:
        m = self.mean()
        return float(np.trapezoid((self._x - m) ** 2 * self._pdf, self._x))

    def rvs(self, size: int | tuple[int, ...] = 1, random_state: Any = None) -> NDArray[np.float64]:
        rng = np.random.default_rng(random_state)
        return self.ppf(rng.random(size))


@dataclass(frozen=True)
class FitReport:
    """What ``law_from_samples(..., method="fit")`` tried: family -> (AIC, KS p-value)."""

    family: str
    table: dict[str, tuple[float, float]]


def law_from_samples(
    samples: ArrayLike,
    *,
    method: str = "kde",
    lower: float | None = None,
    upper: float | None = None,
    families: Sequence[str] = FIT_FAMILIES,
) -> Law:
    """A marginal law from measured or literature values.

    Parameters
    ----------
    samples
        ``(m,)`` finite values, ``m >= 5``.
    method
        ``"kde"``: an `EmpiricalLaw` (bounded kernel density). ``"fit"``: the family of
        ``families`` with the lowest AIC after a maximum-likelihood fit (positive families with
        location 0); the frozen scipy.stats law is returned with ``fit_report`` (`FitReport`)
        set on it.
    lower, upper
        Bounds of the kernel density (``"kde"`` only).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> law = law_from_samples(rng.gamma(4.0, 1e-3, 400), method="fit")
    >>> law.fit_report.family in FIT_FAMILIES
    True
    """
    x = _samples(samples)
    if method == "kde":
        return EmpiricalLaw.from_samples(x, lower=lower, upper=upper)
    if method != "fit":
        raise ValueError(f"method={method!r} must be 'kde' or 'fit'")
    table: dict[str, tuple[float, float]] = {}
    best: tuple[float, Any, str] | None = None
    for name in families:
        family = getattr(stats, name, None)
        if family is None:
            raise ValueError(f"unknown scipy.stats family {name!r}")
        if name in ("lognorm", "gamma", "weibull_min") and x.min() <= 0:
            continue  # positive families cannot hold the data
        with np.errstate(all="ignore"):
            try:
                if name in ("lognorm", "gamma", "weibull_min"):
                    theta = family.fit(x, floc=0.0)
                elif name == "truncnorm":
                    theta = _fit_truncnorm(x)
                else:
                    theta = family.fit(x)
            except (ValueError, RuntimeError, FloatingPointError):
                continue
            frozen = family(*theta)
            loglik = float(np.sum(frozen.logpdf(x)))
        if not math.isfinite(loglik):
            continue
        k = len(theta) - (1 if name in ("lognorm", "gamma", "weibull_min") else 0)
        aic = 2 * k - 2 * loglik
        table[name] = (aic, float(stats.kstest(x, frozen.cdf).pvalue))
        if best is None or aic < best[0]:
            best = (aic, frozen, name)
    if best is None:
        raise ValueError(f"no family of {tuple(families)} could be fitted to the samples")
    law = best[1]
    law.fit_report = FitReport(best[2], table)
    fitted: Law = law  # a frozen scipy.stats law (untyped) with its report
    return fitted


def _fit_truncnorm(x: NDArray[np.float64]) -> tuple[float, float, float, float]:
    """A normal truncated at 0 (for non-negative data), fitted by maximum likelihood."""
    from scipy.optimize import minimize

    if x.min() < 0:
        raise ValueError("truncnorm at 0 needs non-negative data")

    def nll(theta: NDArray[np.float64]) -> float:
        mu, log_s = theta
        s = math.exp(log_s)
        return -float(np.sum(stats.truncnorm.logpdf(x, -mu / s, np.inf, mu, s)))

    res = minimize(nll, [x.mean(), math.log(x.std())], method="Nelder-Mead")
    mu, s = float(res.x[0]), math.exp(float(res.x[1]))
    return (-mu / s, np.inf, mu, s)


#: Family names as the law grammar writes them (chaospy class or scipy.stats name -> family).
_FAMILY_NAMES = {
    "lognormal": "lognormal",
    "lognorm": "lognormal",
    "uniform": "uniform",
    "gamma": "gamma",
    "normal": "normal",
    "norm": "normal",
    "truncnormal": "truncnorm",
    "truncnorm": "truncnorm",
    "weibull_min": "weibull",
}


def describe_marginal(law: Any, name: str, unit: str = "") -> str:
    """One marginal as a user writes it: ``a1 ~ lognormal(mean=3.429 mm/s, std=0.8915 mm/s)``
    (the family and its mean and standard deviation, in the unit a user reads)."""
    from uqdrill._figures import format_quantity

    first: list[str] = []
    if isinstance(law, EmpiricalLaw):
        family, first = "samples", [f"n={law.samples.size}"]
        mean, std = float(np.mean(law.samples)), float(np.std(law.samples, ddof=1))
    elif _is_chaospy(law):
        import chaospy

        family = type(law).__name__.lower()
        mean, std = float(chaospy.E(law)), float(chaospy.Std(law))
    else:
        family = str(getattr(getattr(law, "dist", None), "name", type(law).__name__)).lower()
        mean, std = float(law.mean()), float(law.std())
    scale = abs(mean) if mean != 0.0 else std
    if unit == "rad":  # an angle (a well's inclination) as a user writes it: in degrees
        moments = [f"mean={math.degrees(mean):.4g} deg", f"std={math.degrees(std):.4g} deg"]
    else:
        moments = [
            f"mean={format_quantity(mean, unit, magnitude=scale)}",
            f"std={format_quantity(std, unit, magnitude=scale)}",
        ]
    return f"{name} ~ {_FAMILY_NAMES.get(family, family)}({', '.join(first + moments)})"


def as_marginal(law: Any, name: str = "x") -> Any:
    """``law`` itself if it is a usable marginal, an `EmpiricalLaw` if it is an array of
    samples; raises `TypeError` otherwise."""
    if isinstance(law, np.ndarray | list | tuple):
        return EmpiricalLaw.from_samples(law)
    _Marginal(law, name)  # raises with the reason
    return law


class JointLaw:
    """The joint law of named uncertain parameters: marginals and a Gaussian copula.

    Parameters
    ----------
    marginals
        ``name -> law`` (chaospy, frozen scipy.stats, `EmpiricalLaw`, or an array of samples
        turned into an `EmpiricalLaw`); names are axis names of a `uqdrill.space.ParameterSpace`.
    correlation
        ``(d, d)`` symmetric positive-definite matrix with unit diagonal, in the order of
        ``marginals``; None for independent parameters.
    correlation_kind
        ``"normal"``: the correlation of the normal scores ``Phi^-1(F_i(X_i))`` (the copula's
        own parameter); ``"spearman"``: rank correlations, converted with
        ``rho = 2 sin(pi rho_S / 6)``, exact for the Gaussian copula.

    Examples
    --------
    >>> import chaospy
    >>> law = JointLaw(
    ...     {"a1": chaospy.LogNormal(-5.7, 0.25), "wob": stats.norm(1e5, 5e3)},
    ...     correlation=[[1.0, 0.5], [0.5, 1.0]],
    ... )
    >>> law.rvs(1000, random_state=1).shape
    (1000, 2)
    """

    def __init__(
        self,
        marginals: Mapping[str, Any],
        correlation: ArrayLike | None = None,
        *,
        correlation_kind: str = "normal",
    ) -> None:
        if not isinstance(marginals, Mapping) or not marginals:
            raise ValueError("marginals must be a non-empty mapping name -> law")
        self.names: tuple[str, ...] = tuple(marginals)
        self.marginals: dict[str, Any] = {n: as_marginal(m, n) for n, m in marginals.items()}
        self._m = [_Marginal(self.marginals[n], n) for n in self.names]
        self.correlation = _correlation(correlation, self.names, correlation_kind)
        self._chol = None if self.correlation is None else np.linalg.cholesky(self.correlation)

    @property
    def dim(self) -> int:
        return len(self.names)

    @property
    def independent(self) -> bool:
        return self.correlation is None

    def __repr__(self) -> str:
        dep = "independent" if self.independent else "Gaussian copula"
        return f"JointLaw({', '.join(self.names)}; {dep})"

    def describe(self, units: Mapping[str, str] | None = None) -> str:
        """The law as a user writes it, each value in the unit a user reads (SI ``units`` of
        the parameters, e.g. a space's axis units; `uqdrill._figures.format_quantity`).

        >>> import chaospy
        >>> JointLaw({"a1": chaospy.Uniform(2e-3, 5e-3)}).describe({"a1": "m/s"})
        'a1 ~ uniform(mean=3.5 mm/s, std=0.866 mm/s)'
        """
        units = dict(units or {})
        text = "; ".join(
            describe_marginal(self.marginals[n], n, units.get(n, "")) for n in self.names
        )
        if self.correlation is not None:
            pairs = [
                f"{self.names[i]}–{self.names[j]} {self.correlation[i, j]:+.2f}"
                for i in range(self.dim)
                for j in range(i + 1, self.dim)
                if self.correlation[i, j] != 0.0
            ]
            text += "; Gaussian copula, correlation " + ", ".join(pairs)
        return text

    def __str__(self) -> str:
        return self.describe()

    def ppf(self, u: ArrayLike) -> NDArray[np.float64]:
        """Map ``(n, d)`` independent uniforms to ``(n, d)`` draws of the law (the Rosenblatt
        map of the Gaussian copula: normal scores correlated by its Cholesky factor)."""
        cube: NDArray[np.float64] = np.atleast_2d(np.asarray(u, dtype=float))
        if cube.shape[1] != self.dim:
            raise ValueError(f"u must have {self.dim} columns ({self.names}), got {cube.shape}")
        if self._chol is not None:
            z = special.ndtri(np.clip(cube, 1e-16, 1 - 1e-16)) @ self._chol.T
            cube = special.ndtr(z)
        return np.column_stack([m.ppf(cube[:, j]) for j, m in enumerate(self._m)])

    def rvs(self, size: int, random_state: Any = None) -> NDArray[np.float64]:
        """``(size, d)`` i.i.d. draws, columns in the order of `names`."""
        if isinstance(size, bool) or not isinstance(size, int | np.integer) or size < 0:
            raise ValueError(f"size must be a non-negative integer, got {size!r}")
        rng = np.random.default_rng(random_state)
        return self.ppf(rng.random((int(size), self.dim)))

    def pdf(self, x: ArrayLike) -> NDArray[np.float64]:
        """Joint density at ``(n, d)`` points."""
        return np.exp(self.logpdf(x))

    def logpdf(self, x: ArrayLike) -> NDArray[np.float64]:
        """Log of the joint density at ``(n, d)`` points (``-inf`` outside the support)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        with np.errstate(divide="ignore"):
            out = np.sum([np.log(m.pdf(x[:, j])) for j, m in enumerate(self._m)], axis=0)
        if self.correlation is not None:
            u = np.column_stack([m.cdf(x[:, j]) for j, m in enumerate(self._m)])
            z = special.ndtri(np.clip(u, 1e-16, 1 - 1e-16))
            inv = np.linalg.inv(self.correlation) - np.eye(self.dim)
            _, logdet = np.linalg.slogdet(self.correlation)
            out = out - 0.5 * logdet - 0.5 * np.einsum("ni,ij,nj->n", z, inv, z)
        return np.asarray(out, dtype=float)

    def box_mass(self, lower: ArrayLike, upper: ArrayLike) -> float:
        """Probability of the box ``lower <= X <= upper`` (``(d,)`` each, in `names` order)."""
        lo = np.asarray(lower, dtype=float)
        hi = np.asarray(upper, dtype=float)
        u_lo = np.array([float(m.cdf(lo[j])) for j, m in enumerate(self._m)])
        u_hi = np.array([float(m.cdf(hi[j])) for j, m in enumerate(self._m)])
        if self.correlation is None:
            return float(np.prod(np.clip(u_hi - u_lo, 0.0, 1.0)))
        z_lo = special.ndtri(np.clip(u_lo, 0.0, 1.0))
        z_hi = special.ndtri(np.clip(u_hi, 0.0, 1.0))
        mvn = stats.multivariate_normal(np.zeros(self.dim), self.correlation)
        return float(np.clip(mvn.cdf(z_hi, lower_limit=z_lo), 0.0, 1.0))

    def marginal(self, name: str) -> Any:
        """The marginal law of ``name``."""
        if name not in self.marginals:
            raise KeyError(f"no parameter {name!r} in the law; parameters: {self.names}")
        return self.marginals[name]


def _samples(samples: ArrayLike) -> NDArray[np.float64]:
    if isinstance(samples, str | bytes):
        raise ValueError(f"samples must be numbers, got the string {samples!r}")
    x = np.asarray(samples, dtype=float).ravel()
    if x.size < MIN_SAMPLES:
        raise ValueError(f"a law from samples needs at least {MIN_SAMPLES} values, got {x.size}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"samples must be finite; got {x[~np.isfinite(x)][:3]}")
    if np.ptp(x) == 0:
        raise ValueError(f"all {x.size} samples equal {x[0]:g}: a fixed value, not a law")
    return x


def _scott(x: NDArray[np.float64]) -> float:
    iqr = float(np.subtract(*np.percentile(x, [75, 25])))
    spread = min(float(np.std(x, ddof=1)), iqr / 1.349) if iqr > 0 else float(np.std(x, ddof=1))
    return float(1.06 * spread * x.size ** (-1 / 5))


def _correlation(
    correlation: ArrayLike | None, names: tuple[str, ...], kind: str
) -> NDArray[np.float64] | None:
    if correlation is None:
        return None
    if kind not in ("normal", "spearman"):
        raise ValueError(f"correlation_kind={kind!r} must be 'normal' or 'spearman'")
    r = np.asarray(correlation, dtype=float)
    d = len(names)
    if r.shape != (d, d):
        raise ValueError(f"correlation must be ({d}, {d}) for {names}, got shape {r.shape}")
    if not np.all(np.isfinite(r)) or not np.allclose(r, r.T, atol=1e-12):
        raise ValueError("correlation must be finite and symmetric")
    if not np.allclose(np.diag(r), 1.0, atol=1e-12):
        raise ValueError(f"correlation must have a unit diagonal, got {np.diag(r)}")
    if np.any(np.abs(r) > 1.0):
        raise ValueError("correlation entries must lie in [-1, 1]")
    if kind == "spearman":
        r = 2.0 * np.sin(np.pi * r / 6.0)
    if np.allclose(r, np.eye(d)):
        return None
    eig = np.linalg.eigvalsh(r)
    if eig.min() <= 1e-10:
        raise ValueError(
            f"correlation must be positive definite (smallest eigenvalue {eig.min():.3g}); "
            "the given correlations are inconsistent with each other"
        )
    return r
