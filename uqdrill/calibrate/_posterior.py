"""Priors, the posterior by MCMC (emcee's ensemble sampler) and, in 1-D, on a fine grid."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import chaospy
import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqdrill._io import OutputMixin, fmt
from uqdrill._limits import (
    BYTES_PER_WALKER_EVALUATION,
    BYTES_PER_WALKER_STEP,
    check_count,
    check_memory,
)

__all__ = [
    "ESS_MIN",
    "EXTEND_FACTOR",
    "RHAT_MAX",
    "TAU_SPAN",
    "GridPosterior",
    "McmcPosterior",
    "PosteriorOutputs",
    "Prior",
    "check_sampler_memory",
    "convergence_problems",
    "grid_posterior",
    "sample_posterior",
    "split_rhat",
]


class Prior:
    """A prior on the parameters, restricted to the box the surrogate covers.

    Parameters
    ----------
    bounds : array (d, 2)
        The box (the sweep's range); the posterior lives in it.
    dist : chaospy.Distribution, frozen scipy.stats law, or a sequence of them, optional
        The law before restriction; default: uniform over ``bounds``. A scipy law is 1-D; a
        sequence holds one independent 1-D law per parameter (``None``: uniform over that
        parameter's range).
    """

    def __init__(self, bounds: ArrayLike, dist: Any = None) -> None:
        self.bounds = np.asarray(bounds, dtype=float).reshape(-1, 2)
        if np.any(self.bounds[:, 1] <= self.bounds[:, 0]):
            raise ValueError(f"empty prior box {self.bounds.tolist()}")
        self._marginals: list[Any] | None = None
        if isinstance(dist, list | tuple):
            if len(dist) != len(self.bounds):
                raise ValueError(
                    f"the prior has {len(dist)} marginals, the surrogate {len(self.bounds)} "
                    "parameters"
                )
            self._marginals = [
                chaospy.Uniform(lo, hi) if m is None else m
                for m, (lo, hi) in zip(dist, self.bounds, strict=True)
            ]
            for m in self._marginals:
                if not isinstance(m, chaospy.Distribution) and not all(
                    hasattr(m, a) for a in ("logpdf", "cdf", "ppf")
                ):
                    raise TypeError(f"a prior marginal must be a chaospy or scipy law, not {m!r}")
            self.dist: Any = tuple(self._marginals)
            self._scipy = False
            self._set_mass_outside()
            return
        if dist is None:
            dist = chaospy.J(*(chaospy.Uniform(lo, hi) for lo, hi in self.bounds))
            if len(self.bounds) == 1:
                dist = chaospy.Uniform(*self.bounds[0])
        self._scipy = not isinstance(dist, chaospy.Distribution)
        if self._scipy and not all(hasattr(dist, a) for a in ("logpdf", "cdf", "rvs")):
            raise TypeError(
                f"the prior must be a chaospy or a frozen scipy.stats law, not {dist!r}"
            )
        if (1 if self._scipy else len(dist)) != len(self.bounds):
            raise ValueError(
                f"the prior has {len(dist)} dimensions, the surrogate {len(self.bounds)}"
            )
        self.dist = dist
        self._set_mass_outside()

    def _cdf_box(self, j: int) -> tuple[float, float]:
        """CDF of marginal ``j`` at its box's two ends."""
        m = self._marginals[j]  # type: ignore[index]
        lo, hi = np.ravel(np.asarray(m.cdf(self.bounds[j]), dtype=float))
        return float(lo), float(hi)

    def _set_mass_outside(self) -> None:
        inside = self._mass_inside()
        if inside <= 0.0:
            raise ValueError(
                f"the prior puts no probability on the range the database covers "
                f"{self.bounds.tolist()}; choose a prior that overlaps it"
            )
        #: Prior probability outside the database's range (cut off: no fit is possible there).
        self.mass_outside = 1.0 - inside

    def _mass_inside(self) -> float:
        if self._marginals is not None:
            return float(
                np.prod([hi - lo for lo, hi in (self._cdf_box(j) for j in range(len(self.bounds)))])
            )
        if self._scipy:
            lo, hi = self.dist.cdf(self.bounds[0])
            return float(hi - lo)
        if len(self.bounds) == 1:
            lo, hi = np.ravel(self.dist.cdf(self.bounds[0]))
            return float(hi - lo)
        draws = np.asarray(self.dist.sample(20000, seed=0)).reshape(len(self.bounds), -1).T
        return float(np.mean(self.contains(draws)))

    def contains(self, theta: ArrayLike) -> NDArray[np.bool_]:
        t = np.atleast_2d(np.asarray(theta, dtype=float))
        return np.all((t >= self.bounds[:, 0]) & (t <= self.bounds[:, 1]), axis=1)

    def logpdf(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Log density (unnormalised inside the box) at ``theta (m, d)``: ``(m,)``."""
        t = np.atleast_2d(np.asarray(theta, dtype=float))
        inside = self.contains(t)
        out = np.full(t.shape[0], -np.inf)
        if inside.any() and self._marginals is not None:
            total = np.zeros(int(inside.sum()))
            for j, m in enumerate(self._marginals):
                x = t[inside, j]
                if isinstance(m, chaospy.Distribution):
                    with np.errstate(divide="ignore"):
                        total += np.log(np.asarray(m.pdf(x), dtype=float).reshape(-1))
                else:
                    total += np.asarray(m.logpdf(x), dtype=float)
            out[inside] = total
        elif inside.any() and self._scipy:
            out[inside] = np.asarray(self.dist.logpdf(t[inside, 0]), dtype=float)
        elif inside.any():
            pdf = np.asarray(self.dist.pdf(t[inside].T), dtype=float).reshape(-1)
            with np.errstate(divide="ignore"):
                out[inside] = np.log(pdf)
        return out

    def sample(self, n: int, rng: np.random.Generator) -> NDArray[np.float64]:
        """``n`` draws inside the box, shape ``(n, d)`` (by rejection)."""
        if self._marginals is not None:  # inverse CDF of each marginal on its box: exact
            cols = []
            for j, m in enumerate(self._marginals):
                lo, hi = self._cdf_box(j)
                q = lo + (hi - lo) * rng.random(n)
                x = m.inv(q) if isinstance(m, chaospy.Distribution) else m.ppf(q)
                cols.append(np.clip(np.asarray(x, dtype=float).reshape(-1), *self.bounds[j]))
            return np.column_stack(cols)
        out = np.empty((0, len(self.bounds)))
        while out.shape[0] < n:
            seed = int(rng.integers(2**31))
            if self._scipy:
                draws = np.asarray(self.dist.rvs(size=4 * n, random_state=seed), dtype=float)
            else:
                draws = np.asarray(self.dist.sample(4 * n, seed=seed), dtype=float)
            draws = draws.reshape(len(self.bounds), -1).T
            out = np.vstack([out, draws[self.contains(draws)]])
        return out[:n]

    def describe(self) -> str:
        if self._marginals is not None:
            return " x ".join(_describe_law(m) for m in self._marginals)
        if self._scipy:
            frozen = self.dist
            name = getattr(getattr(frozen, "dist", None), "name", type(frozen).__name__)
            return f"scipy.stats.{name}(args={frozen.args}, kwds={frozen.kwds})"
        return str(self.dist)


def _describe_law(law: Any) -> str:
    if isinstance(law, chaospy.Distribution):
        return str(law)
    name = getattr(getattr(law, "dist", None), "name", type(law).__name__)
    return f"scipy.stats.{name}(args={law.args}, kwds={law.kwds})"


def split_rhat(chains: NDArray[np.float64]) -> NDArray[np.float64]:
    """Split-R-hat (Gelman-Rubin, each chain halved) of ``chains (n_steps, n_chains, d)``."""
    n = chains.shape[0] // 2
    halves = np.concatenate([chains[:n], chains[n : 2 * n]], axis=1)
    means = halves.mean(axis=0)
    within = halves.var(axis=0, ddof=1).mean(axis=0)
    between = n * means.var(axis=0, ddof=1)
    var_hat = (n - 1) / n * within + between / n
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.sqrt(np.where(within > 0.0, var_hat / within, 1.0))


def summarize(samples: NDArray[np.float64], names: tuple[str, ...]) -> dict[str, Any]:
    """Mean, sd, median and the 90 % equal-tailed credible interval of each parameter."""
    out: dict[str, Any] = {}
    for j, name in enumerate(names):
        x = samples[:, j]
        q05, q50, q95 = np.quantile(x, [0.05, 0.5, 0.95])
        out[name] = {
            "mean": float(x.mean()),
            "sd": float(x.std(ddof=1)),
            "median": float(q50),
            "ci90": [float(q05), float(q95)],
        }
    if samples.shape[1] > 1:
        out["correlation"] = np.corrcoef(samples.T).tolist()
    return out


#: Largest split-R-hat (over the walkers, each chain halved) of a converged chain.
RHAT_MAX = 1.05
#: Fewest effective samples per parameter (``n_walkers * n_kept / tau``) of a converged chain.
ESS_MIN = 400.0
#: Autocorrelation times the kept chain must span for emcee's estimate of it to be reliable.
TAU_SPAN = 50.0
#: A chain that misses a threshold is extended, up to this many times the steps asked for.
EXTEND_FACTOR = 4


def check_sampler_memory(
    n_walkers: int, n_steps: int, d: int = 1, n_train: int = 1, *, extended: bool = True
) -> None:
    """Refuse an MCMC run whose chain (``n_steps``, times `EXTEND_FACTOR` with ``extended``:
    the longest extension) or whose vectorised evaluation over ``n_train`` training samples
    would not fit the memory budget (`uqdrill._limits`), before anything is allocated."""
    n_walkers = check_count("n_walkers", n_walkers, least=1)
    n_steps = check_count("n_steps", n_steps, least=1)
    total = n_steps * (EXTEND_FACTOR if extended else 1)
    chain = float(n_walkers) * total * (d + 1) * BYTES_PER_WALKER_STEP
    evaluation = float(n_walkers) * max(n_train, 1) * BYTES_PER_WALKER_EVALUATION
    check_memory(
        f"an MCMC run of {n_walkers} walkers x {total} steps ({d} parameter(s))",
        chain + evaluation,
        "give fewer --walkers or --steps (e.g. --walkers 32 --steps 1500)",
    )


def convergence_problems(
    rhat: NDArray[np.float64],
    ess: NDArray[np.float64],
    tau: NDArray[np.float64],
    n_kept: int,
    names: tuple[str, ...] | None = None,
) -> list[str]:
    """Sentences for each convergence threshold a chain misses (empty: none missed):
    split-R-hat below `RHAT_MAX`, effective sample size at least `ESS_MIN`, a kept chain of
    at least `TAU_SPAN` autocorrelation times (emcee's criterion of a reliable estimate)."""
    names = names or tuple(f"parameter {j}" for j in range(len(rhat)))
    out = []
    bad = [f"{n} {r:.3f}" for n, r in zip(names, rhat, strict=True) if not r < RHAT_MAX]
    if bad:
        out.append(
            f"the chain has not converged: split R-hat {', '.join(bad)} (converged below "
            f"{RHAT_MAX:g}): the walkers disagree"
        )
    low = [f"{n} {e:.0f}" for n, e in zip(names, ess, strict=True) if not e >= ESS_MIN]
    if low:
        out.append(
            f"too few effective samples: ESS {', '.join(low)} (at least {ESS_MIN:g} needed for "
            "the interval's ends)"
        )
    short = [f"{n} {t:.3g}" for n, t in zip(names, tau, strict=True) if not n_kept >= TAU_SPAN * t]
    if short:
        out.append(
            f"the autocorrelation time is not reliable: the {n_kept} steps kept are fewer than "
            f"{TAU_SPAN:g} times tau ({', '.join(short)} steps)"
        )
    return out


@dataclass(frozen=True)
class McmcPosterior:
    """Posterior samples from emcee and their diagnostics.

    Attributes
    ----------
    samples : ndarray (n, d)
        Flattened chain after burn-in (not thinned).
    chains : ndarray (n_steps, n_walkers, d)
    acceptance : float
        Mean acceptance fraction of the walkers.
    tau : ndarray (d,)
        Integrated autocorrelation time (steps), emcee's estimate.
    ess : ndarray (d,)
        Effective sample size ``n_walkers * n_steps / tau``.
    rhat : ndarray (d,)
        Split-R-hat over the walkers.
    tau_reliable : bool
        Whether the chain is longer than `TAU_SPAN` autocorrelation times (emcee's criterion).
    n_steps : int
        Steps run (burn-in included): the steps asked for, or more when the chain was
        extended to meet the thresholds.
    n_steps_asked : int
        Steps asked for.
    problems : list of str
        The convergence thresholds (`convergence_problems`) the final chain still misses;
        empty when it converged.
    log_prob : ndarray (n,) or None
        The log posterior of each sample, as the sampler computed it (None when not kept).
    """

    samples: NDArray[np.float64]
    chains: NDArray[np.float64]
    acceptance: float
    tau: NDArray[np.float64]
    ess: NDArray[np.float64]
    rhat: NDArray[np.float64]
    tau_reliable: bool
    n_steps: int = 0
    n_steps_asked: int = 0
    problems: tuple[str, ...] = ()
    log_prob: NDArray[np.float64] | None = None

    @property
    def converged(self) -> bool:
        return not self.problems

    def diagnostics(self) -> dict[str, Any]:
        return {
            "sampler": "emcee EnsembleSampler (DEMove 0.8, DESnookerMove 0.2)",
            "n_walkers": int(self.chains.shape[1]),
            "n_steps_asked": int(self.n_steps_asked),
            "n_steps_run": int(self.n_steps),
            "n_steps_kept": int(self.chains.shape[0]),
            "acceptance_fraction": self.acceptance,
            "autocorr_time": self.tau.tolist(),
            "autocorr_time_reliable": self.tau_reliable,
            "ess": self.ess.tolist(),
            "rhat": self.rhat.tolist(),
            "converged": self.converged,
            "thresholds": {
                "rhat_below": RHAT_MAX,
                "ess_at_least": ESS_MIN,
                "kept_steps_at_least_tau_times": TAU_SPAN,
                "extended_up_to_steps_asked_times": EXTEND_FACTOR,
            },
            "problems": list(self.problems),
        }


def _burn(n_run: int, burn: int | None) -> int:
    """Steps dropped at the start of a chain of ``n_run`` steps (default a third)."""
    return n_run // 3 if burn is None else min(burn, n_run - 2)


def _chain_state(
    sampler: Any, n_run: int, n_walkers: int, d: int, burn: int | None
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(chains, tau, ess, rhat)`` of the chain so far, its first ``burn`` steps dropped
    (default a third)."""
    import emcee

    chains = sampler.get_chain(discard=_burn(n_run, burn))
    n_kept = chains.shape[0]
    tau = np.array(
        [
            emcee.autocorr.integrated_time(chains[:, :, j], quiet=True)[0]
            if np.ptp(chains[:, :, j]) > 0
            else np.inf
            for j in range(d)
        ]
    )
    return chains, tau, n_walkers * n_kept / tau, split_rhat(chains)


def sample_posterior(
    log_posterior: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    prior: Prior,
    *,
    n_walkers: int = 32,
    n_steps: int = 1500,
    burn: int | None = None,
    rng: np.random.Generator | int | None = None,
    n_init: int = 4000,
    max_steps: int | None = None,
    names: tuple[str, ...] | None = None,
) -> McmcPosterior:
    """Sample ``log_posterior`` (vectorised: ``(m, d) -> (m,)``) with emcee's ensemble sampler
    (differential-evolution moves).

    The walkers start at prior draws resampled by their posterior weight (so that they start
    where the posterior has mass, in any dimension), with a small jitter; the first ``burn``
    steps (default a third) are dropped. A chain that misses a convergence threshold
    (`convergence_problems`: `RHAT_MAX`, `ESS_MIN`, `TAU_SPAN`) is extended, doubling its
    length, up to ``max_steps`` steps (default `EXTEND_FACTOR` times ``n_steps``; give
    ``n_steps`` for none); what it still misses is in ``problems``.
    """
    import emcee

    rng = np.random.default_rng(rng)
    d = len(prior.bounds)
    n_walkers = max(check_count("n_walkers", n_walkers), 2 * d + 2)
    n_steps = check_count("n_steps", n_steps, least=3)
    max_steps = EXTEND_FACTOR * n_steps if max_steps is None else max(int(max_steps), n_steps)
    check_sampler_memory(n_walkers, max_steps, d, extended=False)
    draws = prior.sample(n_init, rng)
    lp = log_posterior(draws)
    if not np.isfinite(lp).any():
        raise ValueError("the posterior is zero at every prior draw: the record cannot be fitted")
    w = np.exp(lp - lp[np.isfinite(lp)].max())
    w = np.where(np.isfinite(w), w, 0.0)
    pick = rng.choice(draws.shape[0], size=n_walkers, p=w / w.sum())
    width = prior.bounds[:, 1] - prior.bounds[:, 0]
    start = draws[pick] + rng.normal(scale=1e-4 * width, size=(n_walkers, d))
    start = np.clip(start, prior.bounds[:, 0], prior.bounds[:, 1])
    # differential-evolution moves mix faster than the default stretch move in few dimensions
    # (integrated autocorrelation time about 5 steps instead of about 18 on a 1-D Gaussian)
    moves = [(emcee.moves.DEMove(), 0.8), (emcee.moves.DESnookerMove(), 0.2)]
    sampler = emcee.EnsembleSampler(
        n_walkers, d, lambda x: log_posterior(np.atleast_2d(x)), vectorize=True, moves=moves
    )
    sampler.random_state = np.random.RandomState(int(rng.integers(2**31))).get_state()
    sampler.run_mcmc(start, n_steps, progress=False)
    n_run = n_steps
    while True:
        chains, tau, ess, rhat = _chain_state(sampler, n_run, n_walkers, d, burn)
        problems = convergence_problems(rhat, ess, tau, chains.shape[0], names)
        if not problems or n_run >= max_steps:
            break
        more = min(n_run, max_steps - n_run)  # double the chain, up to max_steps
        sampler.run_mcmc(None, more, progress=False)
        n_run += more
    return McmcPosterior(
        samples=chains.reshape(-1, d),
        chains=chains,
        acceptance=float(np.mean(sampler.acceptance_fraction)),
        tau=tau,
        ess=ess,
        rhat=rhat,
        tau_reliable=bool(np.all(chains.shape[0] >= TAU_SPAN * tau)),
        n_steps=n_run,
        n_steps_asked=n_steps,
        problems=tuple(problems),
        log_prob=np.asarray(sampler.get_log_prob(discard=_burn(n_run, burn)), float).reshape(-1),
    )


@dataclass(frozen=True)
class GridPosterior:
    """A 1-D posterior on a fine grid (exact up to the grid step, for checking MCMC)."""

    x: NDArray[np.float64]
    density: NDArray[np.float64]
    cdf: NDArray[np.float64]

    def quantile(self, p: ArrayLike) -> NDArray[np.float64]:
        return np.interp(np.asarray(p, dtype=float), self.cdf, self.x)

    def summary(self) -> dict[str, Any]:
        w = np.gradient(self.cdf)
        mean = float(np.sum(w * self.x))
        sd = float(math.sqrt(max(np.sum(w * (self.x - mean) ** 2), 0.0)))
        q05, q50, q95 = self.quantile([0.05, 0.5, 0.95])
        return {
            "mean": mean,
            "sd": sd,
            "median": float(q50),
            "ci90": [float(q05), float(q95)],
            "n_grid": int(self.x.size),
        }


def grid_posterior(
    log_posterior: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    lo: float,
    hi: float,
    *,
    n: int = 4001,
) -> GridPosterior:
    """The 1-D posterior on ``n`` points of ``[lo, hi]``, refined once where its mass is."""

    def on(x: NDArray[np.float64]) -> GridPosterior:
        lp = log_posterior(x[:, None])
        if not np.isfinite(lp).any():
            raise ValueError("the posterior is zero everywhere on the grid")
        dens = np.exp(lp - lp.max())
        cdf = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(x))])
        total = cdf[-1]
        return GridPosterior(x, dens / total, cdf / total)

    coarse = on(np.linspace(lo, hi, n))
    a, b = coarse.quantile([1e-6, 1.0 - 1e-6])
    step = coarse.x[1] - coarse.x[0]
    a, b = max(lo, a - 2 * step), min(hi, b + 2 * step)
    if b - a < 0.5 * (hi - lo):
        return on(np.linspace(a, b, n))
    return coarse


#: Probability levels of the quantiles in a posterior's compact table.
POSTERIOR_LEVELS = (0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95, 0.975, 0.99)


def _r(outputs: PosteriorOutputs) -> Any:
    """The result a `PosteriorOutputs` is mixed into, untyped (its attributes are its own)."""
    return outputs


class PosteriorOutputs(OutputMixin):
    """The compact outputs of a calibration's posterior (`uqdrill.calibrate.CalibrationResult`):
    per parameter its mean (with the Monte Carlo standard error ``sd / sqrt(ESS)``), sd, the
    quantiles at `POSTERIOR_LEVELS` and the chain's diagnostics, in the parameters' own SI
    units; ``raw=True`` gives the MCMC samples instead.

    The class it is mixed into gives ``param_names``, ``samples`` ``(n, d)``, ``mcmc`` (a
    `McmcPosterior`), ``prior`` (a `Prior`), ``likelihood`` (its surrogate's ``space`` names
    the units), ``fit_p_value``, ``warnings`` and ``summary()``.
    """

    OUTPUT_KIND: ClassVar[str] = "posterior"
    OUTPUT_RAW: ClassVar[bool] = True

    def _units(self) -> dict[str, str]:
        space = getattr(_r(self).likelihood.surrogate, "space", None)
        out = {}
        for name in _r(self).param_names:
            if space is not None and name in space.names:
                out[name] = str(space.axis(name).units)
            else:
                out[name] = "m/s" if name == "a1" else "1"
        return out

    def _per_parameter(self) -> dict[str, dict[str, Any]]:
        samples = np.asarray(_r(self).samples, dtype=np.float64)
        mcmc = _r(self).mcmc
        out = {}
        for j, name in enumerate(_r(self).param_names):
            x = samples[:, j]
            sd = float(x.std(ddof=1))
            ess = float(mcmc.ess[j])
            out[name] = {
                "mean": float(x.mean()),
                "mean_error": sd / math.sqrt(ess) if ess > 0 and math.isfinite(ess) else math.nan,
                "sd": sd,
                "quantiles": np.quantile(x, np.asarray(POSTERIOR_LEVELS)),
                "rhat": float(mcmc.rhat[j]),
                "ess": ess,
                "tau": float(mcmc.tau[j]),
            }
        return out

    def to_pandas(self, *, raw: bool = False) -> Any:
        """The posterior as a compact table (``attrs["units"]``; the ``unit`` column gives
        each row's): ``parameter``, ``unit``, ``kind``, ``level``, ``value``, ``error``.

        ``kind`` is ``mean`` (``error``: Monte Carlo standard error), ``sd``, ``quantile``
        (at ``level``), ``rhat``, ``ess``, ``tau`` (steps; unit ``1``); one row
        ``prior_mass_outside`` (parameter ``""``). ``raw=True``: the MCMC samples, one column
        per parameter (``attrs["units"]`` their units).
        """
        import pandas as pd

        units = self._units()
        if raw:
            samples = np.asarray(_r(self).samples, dtype=np.float64)
            table = pd.DataFrame({n: samples[:, j] for j, n in enumerate(units)})
            table.attrs["units"] = units
            return table
        rows: list[dict[str, Any]] = []
        for name, p in self._per_parameter().items():
            u = units[name]
            rows.append({"parameter": name, "unit": u, "kind": "mean", "value": p["mean"]})
            rows[-1]["error"] = p["mean_error"]
            rows.append({"parameter": name, "unit": u, "kind": "sd", "value": p["sd"]})
            for level, q in zip(POSTERIOR_LEVELS, p["quantiles"], strict=True):
                rows.append(
                    {"parameter": name, "unit": u, "kind": "quantile", "level": level, "value": q}
                )
            for kind in ("rhat", "ess", "tau"):
                rows.append({"parameter": name, "unit": "1", "kind": kind, "value": p[kind]})
        mass = float(_r(self).prior.mass_outside)
        rows.append({"parameter": "", "unit": "1", "kind": "prior_mass_outside", "value": mass})
        table = pd.DataFrame(rows, columns=["parameter", "unit", "kind", "level", "value", "error"])
        for column in ("level", "value", "error"):
            table[column] = table[column].astype(float)
        table.attrs["units"] = {"level": "1"}
        return table

    def to_xarray(self, *, raw: bool = False) -> Any:
        """The posterior as a dataset: for each parameter ``P`` the variables ``P_mean``,
        ``P_mean_error``, ``P_sd`` and ``P_quantile`` (dimension ``level``) in its unit;
        ``rhat``, ``ess``, ``tau`` over the dimension ``parameter``; attributes the prior,
        the fit's p-value, the warnings. ``raw=True``: ``P_chain`` (``step``, ``walker``)
        instead of the summaries."""
        import xarray as xr

        units = self._units()
        mcmc = _r(self).mcmc
        attrs = {
            "parameters": list(units),
            "prior": _r(self).prior.describe(),
            "prior_mass_outside": float(_r(self).prior.mass_outside),
            "fit_p_value": float(_r(self).fit_p_value),
            "warnings": list(_r(self).warnings),
            "acceptance": float(mcmc.acceptance),
        }
        data: dict[str, Any] = {}
        if raw:
            chains = np.asarray(mcmc.chains, dtype=np.float64)
            for j, (name, u) in enumerate(units.items()):
                data[f"{name}_chain"] = (
                    ("step", "walker"),
                    chains[:, :, j],
                    {"units": u, "long_name": f"MCMC chain of {name} after burn-in"},
                )
            return xr.Dataset(data, attrs=attrs)
        per = self._per_parameter()
        for name, u in units.items():
            p = per[name]
            data[f"{name}_mean"] = ((), p["mean"], {"units": u, "long_name": f"mean of {name}"})
            data[f"{name}_mean_error"] = (
                (),
                p["mean_error"],
                {"units": u, "long_name": f"Monte Carlo standard error of the mean of {name}"},
            )
            data[f"{name}_sd"] = ((), p["sd"], {"units": u, "long_name": f"sd of {name}"})
            data[f"{name}_quantile"] = (
                "level",
                p["quantiles"],
                {"units": u, "long_name": f"posterior quantile of {name}"},
            )
        for kind, text in (
            ("rhat", "split R-hat"),
            ("ess", "effective sample size"),
            ("tau", "integrated autocorrelation time, steps"),
        ):
            values = [per[n][kind] for n in units]
            data[kind] = ("parameter", values, {"units": "1", "long_name": text})
        coords = {
            "level": ("level", np.asarray(POSTERIOR_LEVELS), {"units": "1", "long_name": "level"}),
            "parameter": ("parameter", list(units), {"long_name": "inferred parameter"}),
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_dict(self) -> dict[str, Any]:
        """``summary()``: everything as plain JSON-able data (SI units)."""
        out: dict[str, Any] = _r(self).summary()
        return out

    def _html_rows(self) -> tuple[str, list[tuple[str, str]]]:
        units = self._units()
        mcmc = _r(self).mcmc
        rows = []
        for name, p in self._per_parameter().items():
            lo, hi = (p["quantiles"][POSTERIOR_LEVELS.index(q)] for q in (0.05, 0.95))
            rows.append(
                (
                    f"{name} [{units[name]}]",
                    f"mean {fmt(p['mean'], p['mean_error'])}, sd {fmt(p['sd'])}, 90 % interval "
                    f"{fmt(float(lo))} to {fmt(float(hi))}",
                )
            )
            rows.append(
                (f"{name} chain", f"R-hat {p['rhat']:.3f}, ESS {p['ess']:.0f}, tau {p['tau']:.3g}")
            )
        n, d = np.shape(_r(self).samples)
        rows.append(("samples", f"{n} ({mcmc.chains.shape[1]} walkers, {d} parameter(s))"))
        rows.append(("acceptance", f"{mcmc.acceptance:.2f}"))
        rows.append(("prior", _r(self).prior.describe()))
        rows.append(("fit p-value", fmt(float(_r(self).fit_p_value))))
        for text in _r(self).warnings:
            rows.append(("warning", str(text)))
        return "Posterior of " + ", ".join(units) + " (mean error: Monte Carlo, one s.e.)", rows
