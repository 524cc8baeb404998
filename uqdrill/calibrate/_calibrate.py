"""Calibrate the friction law on a surface record: posterior of ``a1`` and its prediction."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import NDArray
from scipy import stats as sps

from uqdrill._types import CompactSweepReader, FullSweepReader, SweepReader
from uqdrill.calibrate._likelihood import GaussianSummaryLikelihood, NoiseModel
from uqdrill.calibrate._nd import fit_nd_surrogate, friction_axes, inside_axis
from uqdrill.calibrate._posterior import (
    GridPosterior,
    McmcPosterior,
    PosteriorOutputs,
    Prior,
    check_sampler_memory,
    grid_posterior,
    sample_posterior,
    summarize,
)
from uqdrill.calibrate._record import RecordError, SurfaceRecord
from uqdrill.calibrate._stats import (
    DEFAULT_STATISTICS,
    STATISTICS,
    SummaryStatistics,
    check_statistics,
    database_window,
    estimate_record_sd,
    record_statistics,
)
from uqdrill.calibrate._surrogate import SummarySurrogate, fit_database_surrogate

if TYPE_CHECKING:
    from uqdrill.uq import JointLaw, PropagatedDistribution

__all__ = [
    "CalibrationResult",
    "RecordOutsideDatabase",
    "calibrate",
    "check_params",
    "posterior_joint_law",
    "posterior_law",
    "predictive",
    "resolve_roles",
]

#: A statistic farther than this many noise standard deviations outside the range of the
#: database's samples is refused.
RANGE_SIGMAS = 4.0
#: Goodness-of-fit p-value below which the best fit is refused (no a1 reproduces the record).
FIT_P_MIN = 1e-4
#: In 1-D, an MCMC interval end farther than this many posterior sd from the grid
#: posterior's (exact up to its step) is flagged: the chain has not explored the posterior.
GRID_MISMATCH_SD = 0.5


class RecordOutsideDatabase(RecordError):
    """A record the database cannot explain (statistics out of range, other parameters)."""


def check_params(db_params: Any, stated: Any, swept: Sequence[str] = ()) -> None:
    """Refuse a record taken with parameters other than the database's (except ``a1`` and
    the dotted paths ``swept``, the database's axes).

    ``stated`` is a ``DrillStringParams`` (every field compared) or a nested dict like a
    parameter TOML file (only the fields it states compared; units allowed as in TOML).
    """
    import tomllib

    import tomli_w

    from uqdrill.params import DrillStringParams, from_toml_string, to_toml_string

    if isinstance(stated, DrillStringParams):
        record = stated
        keys = [
            (f.name, g.name)
            for f in dataclasses.fields(record)
            for g in dataclasses.fields(getattr(record, f.name))
        ]
    else:
        document = tomllib.loads(to_toml_string(db_params))  # unstated fields: the database's
        for section, table in stated.items():
            if not isinstance(table, dict):
                raise RecordError(f"the record's parameters: [{section}] must be a table")
            document.setdefault(section, {}).update(table)
        try:
            record = from_toml_string(tomli_w.dumps(document), plausible=False)
        except (ValueError, TypeError) as exc:
            raise RecordError(f"the record's parameters cannot be read: {exc}") from None
        keys = [(s, k) for s, table in stated.items() for k in table]
    cost_only = {("numerics", "max_steps"), ("numerics", "max_wall_time"), ("bit_torque", "a1")}
    cost_only |= {tuple(p.split(".", 1)) for p in swept}  # type: ignore[misc]
    differ = []
    for section, key in keys:
        if (section, key) in cost_only:
            continue
        a = getattr(getattr(db_params, section), key)
        b = getattr(getattr(record, section), key)
        same = (
            np.allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=1e-9, atol=0.0)
            if isinstance(a, int | float | tuple | list) and not isinstance(a, bool)
            else a == b
        )
        if not same:
            differ.append(f"{section}.{key} = {b!r} (database: {a!r})")
    if differ:
        raise RecordOutsideDatabase(
            "the record was taken with parameters other than the database's: "
            + "; ".join(differ)
            + "; calibrate on a database swept with those parameters (uqdrill sweep --params)"
        )


@dataclass
class CalibrationResult(PosteriorOutputs):
    """Posterior of the friction parameter(s) given a record's summary statistics.

    Attributes
    ----------
    names : tuple of str
        Statistics used.
    observed : SummaryStatistics
    likelihood : GaussianSummaryLikelihood
    prior : Prior
    mcmc : McmcPosterior
    grid : GridPosterior or None
        1-D only: the posterior on a fine grid.
    fit_p_value : float
        ``P(chi2_k > chi2 at the best fit)`` with ``k`` the number of statistics (less one
        per parameter when possible); tiny values mean no parameter reproduces the record.
    warnings : list of str
        Flags raised instead of refusals (``allow_outside=True``).
    database_window : (t0, t1) or None
        Part of the database's runs (s) whose statistics the record was compared with, when
        the surrogate was fitted here; a record longer than the analysis window is compared
        with all of it.
    """

    names: tuple[str, ...]
    observed: SummaryStatistics
    likelihood: GaussianSummaryLikelihood
    prior: Prior
    mcmc: McmcPosterior
    grid: GridPosterior | None
    best: NDArray[np.float64]
    fit_p_value: float
    warnings: list[str] = field(default_factory=list)
    database_window: tuple[float, float] | None = None
    #: Digest of everything the result was computed from, when its posterior is in the cache
    #: (an integer seed, the cache on): the key of its output files' cache entries.
    content_key: str | None = field(default=None, repr=False, compare=False)

    def output_file(self, name: str, path: str | os.PathLike[str], write: Any) -> Path:
        """Write one output file by ``write(path)``; of a result with a `content_key`, its
        bytes are kept in the cache (`uqdrill._cache.produced`) and written from there next
        time (a figure, the netCDF: matplotlib and xarray are not imported again for them)."""
        import uqdrill._cache as _cache

        path = Path(path)
        if self.content_key is None or not _cache.enabled():
            write(path)
            return path
        from importlib.metadata import version

        key = {
            "result": self.content_key,
            "output": name,
            "suffix": path.suffix,
            "matplotlib": version("matplotlib"),
            "code": _cache.source_digest(*_OUTPUT_CODE),
        }

        def make() -> bytes:
            write(path)
            return path.read_bytes()

        data = _cache.produced("calibrate-output", key, make, fmt=OUTPUT_FORMAT)
        if not path.exists() or path.read_bytes() != data:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        return path

    @property
    def param_names(self) -> tuple[str, ...]:
        return tuple(self.likelihood.surrogate.param_names)

    @property
    def samples(self) -> NDArray[np.float64]:
        return self.mcmc.samples

    def summary(self) -> dict[str, Any]:
        """Everything as plain JSON-able data (SI units)."""
        mu, sd = self.likelihood.predicted(self.best[None, :])
        pm, psd = self.likelihood.predicted(self.thinned(400))
        out: dict[str, Any] = {
            "parameters": list(self.param_names),
            "posterior": summarize(self.samples, self.param_names),
            "diagnostics": self.mcmc.diagnostics(),
            "prior": {
                "law": self.prior.describe(),
                "bounds": self.prior.bounds.tolist(),
                "mass_outside_database": self.prior.mass_outside,
            },
            "statistics": {
                n: {
                    "unit": STATISTICS[n][0],
                    "observed": float(self.likelihood.y[i]),
                    "noise_sd": float(self.likelihood.noise_sd[i]),
                    "record_sd": float(self.likelihood.record_sd[i]),
                    "predicted_at_best": float(mu[0, i]),
                    "total_sd_at_best": float(sd[0, i]),
                    "posterior_predictive_mean": float(pm[:, i].mean()),
                    "posterior_predictive_sd": float(
                        math.sqrt(pm[:, i].var() + np.mean(psd[:, i] ** 2))
                    ),
                }
                for i, n in enumerate(self.names)
            },
            "record": {
                "duration_s": self.observed.duration,
                "window_s": list(self.observed.window) if self.observed.window else None,
                "record_length_error": (
                    self.observed.record_sd_source
                    or (
                        "given"
                        if any(self.observed.record_sd.get(n, 0.0) > 0 for n in self.names)
                        else "none (no sd given: not added to the noise)"
                    )
                ),
                "stick_slip_flag": self.observed.stick_slip,
            },
            "database_window_s": list(self.database_window) if self.database_window else None,
            "best_fit": self.best.tolist(),
            "fit_p_value": self.fit_p_value,
            "warnings": list(self.warnings),
        }
        sur = self.likelihood.surrogate
        if hasattr(sur, "describe"):
            out["surrogate"] = sur.describe()
            out["conditioned_on"] = dict(getattr(sur, "fixed", {}))
            pri = self.prior.sample(20000, np.random.default_rng(0))
            post_sd = self.samples.std(axis=0, ddof=1)
            out["posterior_sd_over_prior_sd"] = {
                n: float(post_sd[j] / pri[:, j].std(ddof=1)) for j, n in enumerate(self.param_names)
            }
        if self.grid is not None:
            out["grid_posterior"] = {self.param_names[0]: self.grid.summary()}
        return out

    def thinned(self, n: int, rng: int = 0) -> NDArray[np.float64]:
        """At most ``n`` posterior samples, drawn without replacement: ``(<= n, d)``."""
        s = self.samples
        if s.shape[0] <= n:
            return s
        return s[np.random.default_rng(rng).choice(s.shape[0], n, replace=False)]

    def write(
        self,
        out_dir: str | os.PathLike[str],
        *,
        figures: bool = True,
        extra: Mapping[str, Any] | None = None,
        written: Mapping[str, str | os.PathLike[str]] | None = None,
    ) -> dict[str, str]:
        """Write ``calibration.json`` (with ``extra`` added), ``posterior_samples.csv``, figures;
        ``written``: files the caller wrote, listed with them (in the JSON and the return)."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = {"summary": out / "calibration.json", "samples": out / "posterior_samples.csv"}
        with open(files["samples"], "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([f"{p} [{_unit(self, p)}]" for p in self.param_names])
            w.writerows(self.samples.tolist())
        if figures:
            from uqdrill.calibrate._plots import plot_pairs, plot_prior_posterior, plot_statistics

            pairs = len(self.param_names) > 1
            plot = plot_pairs if pairs else plot_prior_posterior
            files["prior_posterior"] = self.output_file(
                "plot_pairs" if pairs else "plot_prior_posterior",
                out / "prior_posterior.png",
                lambda p: plot(self, p),
            )
            files["statistics"] = self.output_file(
                "plot_statistics", out / "statistics.png", lambda p: plot_statistics(self, p)
            )
        files.update({k: Path(v) for k, v in (written or {}).items()})
        summary = self.summary()
        summary.update(extra or {})
        summary["files"] = {k: str(v) for k, v in files.items()}
        with open(files["summary"], "w") as fh:
            json.dump(_finite(summary), fh, indent=2, allow_nan=False, default=_jsonable)
        return {k: str(v) for k, v in files.items()}


def _unit(result: CalibrationResult, name: str) -> str:
    """SI unit of parameter ``name`` (from the surrogate's space; ``m/s`` for ``a1``)."""
    space = getattr(result.likelihood.surrogate, "space", None)
    if space is not None and name in space.names:
        return str(space.axis(name).units)
    return "m/s" if name == "a1" else ""


def _finite(obj: Any) -> Any:
    """``obj`` with every non-finite float replaced by ``None`` (JSON has no NaN)."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    if isinstance(obj, float | np.floating) and not math.isfinite(obj):
        return None
    return obj


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"cannot write {type(obj).__name__} as JSON")


def posterior_law(result: CalibrationResult, *, n: int = 500) -> Any:
    """A chaospy law of ``a1`` from the posterior: a Gaussian KDE of (at most ``n``) samples.

    The kernel bandwidth is chaospy's default (Scott's rule), which widens the law by a few per
    cent of its sd; more samples make the propagation slower (each CDF evaluation sums over
    them) without changing the predictive visibly. Its tails may reach beyond the database's
    range; pass the law to ``uqdrill.propagate`` with ``truncate=True`` (the amount is
    reported as ``mass_outside``).
    """
    import chaospy

    s = result.thinned(n)
    if s.shape[1] != 1:
        return chaospy.GaussianKDE(s.T)
    return chaospy.GaussianKDE(s[:, 0])


def posterior_joint_law(result: CalibrationResult, *, n: int = 2000) -> JointLaw:
    """The posterior of several parameters as a `uqdrill.uq.JointLaw`: each marginal a
    bounded kernel density of (at most ``n``) samples on the database's range, joined by a
    Gaussian copula with the samples' rank (Spearman) correlation. The copula keeps the
    posterior's correlation but not a curved shape of its joint density."""
    from scipy.stats import spearmanr

    from uqdrill.uq import JointLaw, law_from_samples

    s = result.thinned(n)
    bounds = result.prior.bounds
    marginals = {
        name: law_from_samples(s[:, j], lower=float(bounds[j, 0]), upper=float(bounds[j, 1]))
        for j, name in enumerate(result.param_names)
    }
    rho = np.atleast_2d(spearmanr(s).statistic) if s.shape[1] > 1 else None
    if rho is not None and rho.shape != (s.shape[1], s.shape[1]):
        rho = None
    return JointLaw(marginals, correlation=rho, correlation_kind="spearman")


def predictive(
    db: SweepReader, result: CalibrationResult, qoi: Any = None, **opts: Any
) -> PropagatedDistribution:
    """Posterior predictive output law of ``qoi`` (default the pooled bit speed), through
    :func:`uqdrill.uq.propagate` (its default method for the database at hand): with
    :func:`posterior_law` on a 1-D database, with :func:`posterior_joint_law` at the values the
    calibration was conditioned on for an N-D one.
    """
    from uqdrill.uq import PooledChannel

    qoi = PooledChannel("bit_speed") if qoi is None else qoi
    key = predictive_key(db, result, qoi, opts)
    if key is None:
        return _predictive(db, result, qoi, opts)
    import uqdrill._cache as _cache

    law: PropagatedDistribution = _cache.fitted(
        "calibrate-predictive",
        key,
        lambda: _predictive(db, result, qoi, opts),
        fmt=OUTPUT_FORMAT,
        check=lambda x: type(x).__name__ == "PropagatedDistribution",
    )
    return law


def predictive_key(
    db: Any, result: CalibrationResult, qoi: Any, opts: Mapping[str, Any]
) -> dict[str, Any] | None:
    """The cache key of a posterior predictive law: the database's content, the result's
    `CalibrationResult.content_key`, the QoI, the options and the code; None without them."""
    import uqdrill._cache as _cache

    if result.content_key is None or not _cache.enabled():
        return None
    ident = _cache.database_identity(db)
    if ident is None:
        return None
    return {
        "database": ident,
        "result": result.content_key,
        "qoi": repr(qoi),
        "options": {k: repr(v) for k, v in sorted(opts.items())},
        "code": _cache.source_digest(
            "uqdrill.calibrate._calibrate",
            "uqdrill.uq._propagate",
            "uqdrill.uq._propagate_nd",
            "uqdrill.uq._nd",
            "uqdrill.uq._joint",
            "uqdrill.uq._quadrature",
            "uqdrill.uq._propagated",
        ),
    }


def _predictive(
    db: SweepReader, result: CalibrationResult, qoi: Any, opts: Mapping[str, Any]
) -> PropagatedDistribution:
    from uqdrill.uq import propagate

    space = getattr(db, "space", None)
    if space is not None and space.dim > 1:
        fixed = dict(getattr(result.likelihood.surrogate, "fixed", {}))
        return propagate(
            db,
            posterior_joint_law(result),
            qoi,
            design_point=fixed,
            truncate=True,
            mass_tol=0.999,
            **opts,
        )
    return propagate(db, posterior_law(result), qoi, truncate=True, mass_tol=1.0, **opts)


def _outside_ranges(
    surrogate: SummarySurrogate, names: Sequence[str], y: NDArray[np.float64], sd: NDArray
) -> list[str]:
    out = []
    for i, n in enumerate(names):
        lo, hi = surrogate.range_[surrogate.names.index(n)]
        if y[i] < lo - RANGE_SIGMAS * sd[i] or y[i] > hi + RANGE_SIGMAS * sd[i]:
            unit = STATISTICS[n][0]
            out.append(
                f"{n} = {y[i]:.4g} {unit} lies outside [{lo:.4g}, {hi:.4g}] {unit}, the range "
                f"the database's samples produce, by more than {RANGE_SIGMAS:g} noise sd "
                f"({sd[i]:.3g} {unit})"
            )
    return out


def resolve_roles(
    space: Any, infer: Sequence[str] | None, fixed: Mapping[str, float] | None
) -> tuple[tuple[str, ...], dict[str, float]]:
    """The axes inferred and the ones conditioned on, checked (see :func:`calibrate`).

    Raises
    ------
    RecordOutsideDatabase
        A conditioned value outside the database's range.
    RecordError
        An axis neither inferred nor fixed, an unknown axis, nothing to infer.
    """
    fixed = dict(fixed or {})
    names = list(space.names)
    unknown = [n for n in [*(infer or ()), *fixed] if n not in names]
    if unknown:
        raise RecordError(f"the database has no axis {unknown}; its axes are {names}: name those")
    for n, v in fixed.items():
        axis = space.axis(n)
        if not inside_axis(axis, v):
            raise RecordOutsideDatabase(
                f"the record was taken at {n} = {v:g} {axis.units}, outside the database's "
                f"range [{axis.lo:g}, {axis.hi:g}] {axis.units}; calibrate on a database "
                "swept over that value (the surrogate is not extrapolated)"
            )
    if infer is None:
        infer = [n for n in friction_axes(space) if n not in fixed]
    infer = tuple(infer)
    if not infer:
        raise RecordError(
            f"nothing to infer: every friction coefficient of the database ({names}) is fixed"
        )
    both = sorted(set(infer) & set(fixed))
    if both:
        raise RecordError(f"{both} are both inferred and fixed; give each axis one role")
    missing = [n for n in names if n not in infer and n not in fixed]
    if missing:
        shown = ", ".join(f"{n}=..." for n in missing)
        raise RecordError(
            f"the database's axes {missing} are operating conditions the record was taken at: "
            f"give their values ({shown}, e.g. the weight on bit the driller set), or infer "
            "them too by naming them among the parameters"
        )
    return infer, fixed


#: Share of the posterior in the outer 2 % of a parameter's range above which the posterior
#: is flagged as pressed against the database's edge (the truth may lie outside it).
EDGE_SHARE = 0.25


def _edge_warnings(
    samples: NDArray[np.float64], bounds: NDArray, names: Sequence[str], space: Any = None
) -> list[str]:
    out = []
    for j, n in enumerate(names):
        lo, hi = bounds[j]
        x = samples[:, j]
        log = space is not None and n in space.names and space.axis(n).scale == "log"
        if log and lo > 0:  # the outer 2 % of a log axis in log units
            x, lo_t, hi_t = np.log(np.maximum(x, lo)), math.log(lo), math.log(hi)
        else:
            lo_t, hi_t = lo, hi
        band = 0.02 * (hi_t - lo_t)
        for side, share in (
            ("lower", float(np.mean(x < lo_t + band))),
            ("upper", float(np.mean(x > hi_t - band))),
        ):
            if share > EDGE_SHARE:
                out.append(
                    f"{share:.0%} of the posterior of {n} lies in the outer 2 % of the "
                    f"database's range at its {side} end ({lo:.4g} .. {hi:.4g}): the record may "
                    "come from a case outside the database"
                )
    return out


def _grid_mismatch(mcmc: McmcPosterior, gp: GridPosterior, name: str) -> list[str]:
    """A 1-D chain whose 90 % interval ends or median lie more than `GRID_MISMATCH_SD`
    posterior sd from the grid posterior's: flagged (the chain has not explored it)."""
    grid = gp.summary()
    chain = np.quantile(mcmc.samples[:, 0], [0.05, 0.5, 0.95])
    exact = np.array([grid["ci90"][0], grid["median"], grid["ci90"][1]])
    sd = grid["sd"]
    if not (sd > 0.0) or np.all(np.abs(chain - exact) <= GRID_MISMATCH_SD * sd):
        return []
    return [
        f"MCMC: the chain's 90 % interval of {name} [{chain[0]:.4g}, {chain[2]:.4g}] (median "
        f"{chain[1]:.4g}) differs from the exact grid posterior's [{exact[0]:.4g}, "
        f"{exact[2]:.4g}] (median {exact[1]:.4g}) by more than {GRID_MISMATCH_SD:g} posterior "
        "sd: the chain has not explored the posterior; run more --steps or --walkers (the "
        "grid posterior, grid_posterior in the JSON, is the one to read)"
    ]


def _record_warnings(
    observed: SummaryStatistics, names: Sequence[str], db_params: Any
) -> list[str]:
    """What the statistics leave out: a record-length error, the database's start-up."""
    out = []
    if not any(observed.record_sd.get(n, 0.0) > 0.0 for n in names):
        out.append(
            "the statistics carry no record-length error (sd), so none is added to the noise: "
            "the posterior is narrower than one from the same data as a record; give each "
            'statistic as {"value": ..., "sd": ...} in the JSON, or its "duration" (s) to '
            "estimate them from the database's runs, or calibrate on the record"
        )
    window = observed.window
    start = getattr(getattr(db_params, "analysis", None), "analysis_start", None)
    if window is not None and start is not None and window[0] < start - 1e-9:
        out.append(
            f"the record's statistics cover [{window[0]:g}, {window[1]:g}] s, which begins "
            f"before the database's analysis window (analysis.analysis_start = {start:g} s; its "
            "runs' start-up is left out there): if the record's time starts at the start-up, "
            f"give --window {start:g},{window[1]:g} (window=...) to leave it out too"
        )
    return out


def calibrate(
    db: FullSweepReader | CompactSweepReader | None,
    observed: SurfaceRecord | SummaryStatistics,
    *,
    noise: NoiseModel | None = None,
    prior: Prior | Any | None = None,
    statistics: Sequence[str] | None = None,
    window: tuple[float | None, float | None] | None = None,
    surrogate: SummarySurrogate | None = None,
    params: Any = None,
    infer: Sequence[str] | None = None,
    fixed: Mapping[str, float] | None = None,
    allow_outside: bool = False,
    n_walkers: int = 32,
    n_steps: int = 1500,
    max_steps: int | None = None,
    grid: bool = True,
    random_state: np.random.Generator | int | None = None,
) -> CalibrationResult:
    """Posterior of the friction parameter(s) given a surface record (or its statistics).

    Parameters
    ----------
    db : sweep reader
        A sweep database with ``top_torque`` and ``top_speed`` channels (full store), over
        ``a1`` alone or over an N-D space (``db.space``). Not read when ``surrogate`` is given
        (except for a parameter check).
    observed : SurfaceRecord or SummaryStatistics
    noise : NoiseModel, optional
        Measurement noise (default :class:`NoiseModel`'s).
    prior : Prior or chaospy.Distribution, optional
        Default: uniform over the database's range.
    statistics : sequence of str, optional
        Statistics used (default :data:`DEFAULT_STATISTICS` that the record has).
    window : (t0, t1), optional
        Analysis window of a record (s); default the whole record.
    surrogate : summary surrogate, optional
        Default: :func:`fit_database_surrogate` of ``db`` over the last part of its runs as
        long as the record (:func:`database_window`).
    params : DrillStringParams or dict, optional
        Parameters the record was taken with, checked against the database's (the axes the
        database sweeps excepted).
    infer : sequence of str, optional
        N-D database: the axes whose posterior is wanted (default: its friction
        coefficients ``a1`` .. ``a5`` that are not in ``fixed``).
    fixed : mapping, optional
        N-D database: axis -> value (SI) the record was taken at, conditioned on (e.g. the
        weight on bit the driller set). Every axis must be inferred or fixed.
    allow_outside : bool
        Flag a record outside the database in ``warnings`` instead of refusing it.
    n_walkers, n_steps : int
        emcee's settings (checked against the memory budget before any work,
        `uqdrill._limits`).
    max_steps : int, optional
        Steps a chain that misses a convergence threshold is extended to (default
        `uqdrill.calibrate._posterior.EXTEND_FACTOR` times ``n_steps``; ``n_steps``: never);
        what it still misses is in ``warnings`` (`uqdrill.calibrate._posterior.RHAT_MAX`,
        ``ESS_MIN``, ``TAU_SPAN``).
    grid : bool
        Also compute the exact posterior on a grid (1-D only).

    Raises
    ------
    RecordOutsideDatabase
        The record's statistics lie far outside anything the database produces, no parameter
        in the box fits them (goodness-of-fit p-value below ``FIT_P_MIN``), its stated
        parameters differ from the database's, or a conditioned value lies outside the
        database's range; unless ``allow_outside`` (the last one is always refused).
    RecordError
        A record that cannot be used (too short window, missing statistics, ...).
    """
    check_sampler_memory(
        n_walkers,
        n_steps if max_steps is None else max(max_steps, n_steps),
        len(infer) if infer else 1,
        len(db) if db is not None and hasattr(db, "__len__") else 1,
        extended=max_steps is None,
    )
    noise = NoiseModel() if noise is None else noise
    if isinstance(observed, SurfaceRecord):
        observed = record_statistics(observed, window=window, white_sd=noise.white_sd)
    warnings: list[str] = []
    stated = params if params is not None else observed.params
    db_params: Any = getattr(db, "params", None)  # optional (a stand-in may have none)
    if stated is not None and db_params is not None:
        try:
            check_params(db_params, stated, swept=getattr(getattr(db, "space", None), "paths", ()))
        except RecordOutsideDatabase as exc:
            if not allow_outside:
                raise
            warnings.append(str(exc))
    db_window = None
    if db is not None and getattr(db, "store", "full") == "compact":
        t = np.asarray(db.t, dtype=float)
        span = float(t[-1]) - float(db_params.analysis.analysis_start)
        if math.isfinite(observed.duration) and observed.duration < 0.9 * span:
            warnings.append(
                f"the database is a compact store: its statistics cover the whole analysis "
                f"window ({span:g} s of each run), the record only {observed.duration:g} s; "
                "where oscillations still decay the two differ"
            )
    if surrogate is None:
        if db is None:
            raise ValueError("calibrate needs a database, or a surrogate fitted to one")
        names_all = tuple(statistics) if statistics is not None else DEFAULT_STATISTICS
        db_window = database_window(db, observed.duration)

        space = getattr(db, "space", None)
        if space is not None and space.dim > 1:
            infer, fixed = resolve_roles(space, infer, fixed)
            sur: SummarySurrogate = fit_nd_surrogate(
                db, names_all, infer=infer, fixed=fixed, window=db_window
            )
        else:
            sur = fit_database_surrogate(db, names_all, window=db_window)
    else:
        sur = surrogate
    if statistics is None:
        statistics = [n for n in DEFAULT_STATISTICS if n in observed.values and n in sur.names]
    names = check_statistics(statistics)
    if db is not None and observed.window is None:  # statistics given without their record
        observed = estimate_record_sd(cast(FullSweepReader, db), observed, names)
    like = GaussianSummaryLikelihood(sur, observed, noise, names=names)
    sd = np.sqrt(like.fixed_var + like.white**2)
    problems = _outside_ranges(sur, names, like.y, sd)
    if problems:
        message = (
            "the record lies outside what the database covers: "
            + "; ".join(problems)
            + ". It was probably taken with another drill string or operating point; "
            "calibrate on a database swept for that case"
        )
        if not allow_outside:
            raise RecordOutsideDatabase(message)
        warnings.append(message)
    if prior is None:
        prior = Prior(sur.bounds)
    elif not isinstance(prior, Prior):
        prior = Prior(sur.bounds, prior)

    def log_post(theta: NDArray[np.float64]) -> NDArray[np.float64]:
        lp = prior.logpdf(theta)
        ok = np.isfinite(lp)
        out = np.full(lp.shape, -np.inf)
        if ok.any():
            out[ok] = lp[ok] + like(theta[ok])
        return out

    rng = np.random.default_rng(random_state)
    gp = None
    if grid and len(sur.bounds) == 1:
        gp = grid_posterior(log_post, *sur.bounds[0])
        best = np.array([gp.x[np.argmax(gp.density)]])  # checked before sampling
    mcmc = None
    sampling = dict(
        n_walkers=n_walkers, n_steps=n_steps, max_steps=max_steps, names=sur.param_names
    )
    post_key = _posterior_key(like, prior, sampling, random_state)
    if gp is None:
        mcmc = _sample(log_post, prior, rng, sampling, post_key)
        best = mcmc.samples[_best_index(log_post, mcmc, post_key)]
    chi2 = float(like.chi2(best[None, :])[0])
    dof = max(len(names) - len(best), 1)
    p_value = float(sps.chi2.sf(chi2, dof))
    if p_value < FIT_P_MIN:
        message = (
            f"no {', '.join(sur.param_names)} in the database's range reproduces the "
            f"record: at the best fit the statistics are off by chi^2 = {chi2:.3g} over "
            f"{dof} degree(s) of freedom (p = {p_value:.2g} < {FIT_P_MIN:g}); check the units "
            "and the noise model, or the record comes from a case the database does not cover"
        )
        if not allow_outside:
            raise RecordOutsideDatabase(message)
        warnings.append(message)
    if mcmc is None:
        mcmc = _sample(log_post, prior, rng, sampling, post_key)
    warnings += [f"MCMC: {p}" for p in mcmc.problems]
    if gp is not None:
        warnings += _grid_mismatch(mcmc, gp, sur.param_names[0])
    warnings += _record_warnings(observed, names, db_params)
    warnings += _edge_warnings(
        mcmc.samples, prior.bounds, sur.param_names, getattr(sur, "space", None)
    )
    result = CalibrationResult(
        names, observed, like, prior, mcmc, gp, best, p_value, warnings, db_window
    )
    if post_key is not None:
        result.content_key = _digest(
            {
                "posterior": post_key,
                "grid": None if gp is None else _array_digest(gp.x, gp.density),
                "best": _array_digest(best),
                "fit_p_value": repr(p_value),
                "warnings": list(warnings),
                "database_window": repr(db_window),
                "statistics": list(names),
            }
        )
    return result


#: Version of the cached posterior samples (with the package version and the code's digest).
POSTERIOR_FORMAT = "calibrate-posterior-1"
#: Version of a calibration's cached output files (figures, netCDF, predictive law).
OUTPUT_FORMAT = "calibrate-output-1"
#: The modules whose code writes a calibration's output files (in their cache keys).
_OUTPUT_CODE = (
    "uqdrill.calibrate._calibrate",
    "uqdrill.calibrate._posterior",
    "uqdrill.calibrate._plots",
    "uqdrill._figures",
    "uqdrill._io",
)
#: The modules whose code computes a posterior (their source is in its cache key).
_POSTERIOR_CODE = (
    "uqdrill.calibrate._calibrate",
    "uqdrill.calibrate._posterior",
    "uqdrill.calibrate._likelihood",
    "uqdrill.calibrate._nd",
    "uqdrill.calibrate._surrogate",
    "uqdrill.calibrate._stats",
)


def _digest(obj: Any) -> str:
    import hashlib

    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=repr).encode()).hexdigest()[:40]


def _array_digest(*arrays: Any) -> str:
    import hashlib

    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(np.asarray(a, dtype=float))
        h.update(f"{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _posterior_key(
    like: Any, prior: Any, sampling: Mapping[str, Any], random_state: Any
) -> dict[str, Any] | None:
    """The cache key of a posterior: a content hash of the log posterior's every input (the
    likelihood with its surrogate, observed statistics and noise, the prior), the sampler's
    settings, the seed, emcee's version and the code's digest; None when the cache is off or
    the seed is not an integer (a Generator's state, or None: fresh entropy)."""
    import hashlib
    import pickle

    import uqdrill._cache as _cache

    if not _cache.enabled() or isinstance(random_state, bool):
        return None
    if not isinstance(random_state, int | np.integer):
        return None
    sur = like.surrogate
    sur_key = getattr(sur, "content_key", None)
    rest = {k: v for k, v in vars(like).items() if k != "surrogate"}
    try:
        if sur_key is not None:  # a cached fit: its content key and the values it is at
            fixed = sorted((k, repr(float(v))) for k, v in getattr(sur, "fixed", {}).items())
            blob = pickle.dumps((sur_key, fixed, rest), protocol=pickle.HIGHEST_PROTOCOL)
        else:
            blob = pickle.dumps((sur, rest), protocol=pickle.HIGHEST_PROTOCOL)
    except (pickle.PicklingError, TypeError, AttributeError):
        return None
    law = _law_text(getattr(prior, "dist", None))
    if law is None:
        return None
    from importlib.metadata import version

    return {
        "likelihood": hashlib.sha256(blob).hexdigest(),
        "prior": {
            "type": type(prior).__qualname__,
            "bounds": [[repr(float(v)) for v in row] for row in np.asarray(prior.bounds)],
            "law": law,
            "mass_outside": repr(float(getattr(prior, "mass_outside", math.nan))),
        },
        "sampling": {k: repr(v) for k, v in sorted(sampling.items())},
        "seed": int(random_state),
        "emcee": version("emcee"),
        "code": _cache.source_digest(*_POSTERIOR_CODE),
    }


def _best_index(log_post: Any, mcmc: McmcPosterior, key: dict[str, Any] | None) -> int:
    """Index of the sample of highest log posterior: from the values the sampler computed
    when it has them, else one evaluation at every sample (kept in the cache)."""
    import uqdrill._cache as _cache

    kept = mcmc.log_prob
    if kept is not None and kept.shape == (len(mcmc.samples),):
        return int(np.argmax(kept))

    def run() -> int:
        return int(np.argmax(log_post(mcmc.samples)))

    if key is None:
        return run()
    index: int = _cache.fitted(
        "calibrate-posterior",
        {**key, "what": "index of the highest log posterior"},
        run,
        fmt=POSTERIOR_FORMAT,
        check=lambda i: isinstance(i, int) and 0 <= i < len(mcmc.samples),
    )
    return index


def _law_text(law: Any) -> str | None:
    """A law as exact text: chaospy's ``repr`` (every parameter, shortest exact floats), a
    frozen scipy.stats law's name and arguments, a tuple of them; None for another object
    (whose pickle is not the same bytes for the same law: it is not cached)."""
    import chaospy

    if isinstance(law, tuple | list):
        parts = [_law_text(m) for m in law]
        return None if any(p is None for p in parts) else "(" + ", ".join(parts) + ")"  # type: ignore[arg-type]
    if isinstance(law, chaospy.Distribution):
        return f"chaospy {law!r}"
    dist = getattr(law, "dist", None)
    if dist is not None and hasattr(law, "args") and hasattr(law, "kwds"):
        args = ", ".join(repr(float(a)) for a in law.args)
        kwds = ", ".join(f"{k}={float(v)!r}" for k, v in sorted(law.kwds.items()))
        return f"scipy.stats {type(dist).__module__}.{getattr(dist, 'name', '?')}({args}; {kwds})"
    return None


def _sample(
    log_post: Any,
    prior: Any,
    rng: np.random.Generator,
    sampling: Mapping[str, Any],
    key: dict[str, Any] | None,
) -> McmcPosterior:
    """`sample_posterior` of ``log_post``, or its samples and diagnostics from the cache (the
    same log posterior, settings and seed: the same chain)."""
    import uqdrill._cache as _cache

    def run() -> McmcPosterior:
        return sample_posterior(log_post, prior, rng=rng, **sampling)

    if key is None:
        return run()
    out: McmcPosterior = _cache.fitted(
        "calibrate-posterior",
        key,
        run,
        fmt=POSTERIOR_FORMAT,
        check=lambda m: isinstance(m, McmcPosterior),
    )
    return out


def statistics_from_mapping(values: Mapping[str, float], **kwargs: Any) -> SummaryStatistics:
    """Summary statistics from a mapping name -> value (SI), e.g. for tests."""
    return SummaryStatistics(dict(values), **kwargs)
