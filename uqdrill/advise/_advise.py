"""`advise`: from a rig record to the fastest setpoint the stick-slip risk allows.

The chain, every step from the cached database (no simulation):

1. the steady part of the record (`uqdrill.advise.steady_part`, or the window given);
2. the posterior of the friction parameter(s) given that part, conditioned on the current
   setpoint (`uqdrill.calibrate.calibrate`);
3. at the current setpoint, under the posterior: P(sustained stick-slip), E[SSI], E[ROP] and
   the pooled bit-speed law, each with its error (`uqdrill.uq.propagate`);
4. the stochastic stability map under the posterior (`uqdrill.maps.stability_map`, with the
   E[ROP] field and, given a torque limit, the peak top-drive torque);
5. the setpoint maximising E[ROP] subject to ``P + WINDOW_SIGMAS s.e. <= risk`` and the limits
   (`best_setpoint`), then the numbers at it by `propagate` (the same surrogates and law as
   the map), and the largest safe WOB at each speed (`StabilityMap.largest_safe_wob`).

Every error is one standard error (surrogate and quadrature); the ROP gain's error combines
the two points' errors as if independent.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uqdrill._data import data_dir
from uqdrill._io import write_json, write_netcdf
from uqdrill.advise._errors import AdviseError
from uqdrill.advise._las import RigRecord, read_rig_record
from uqdrill.advise._optimize import Choice, best_setpoint
from uqdrill.advise._steady import SteadyPart, steady_part
from uqdrill.calibrate import SurfaceRecord

__all__ = ["DEFAULT_DATABASE", "Advice", "Estimate", "PointPrediction", "advise"]

#: The shipped database advise reads by default (a1 uncertain; WOB and top-drive speed design).
DEFAULT_DATABASE = "envelope_sweep.h5"
RPM = 2.0 * math.pi / 60.0
_FIELDS = ("p_sustained", "mean_ssi", "mean_rop")
#: Draws of the posterior kept (stratified quantiles of the grid posterior in one parameter).
N_DRAWS = 2000
#: The cross-checking chain of a one-parameter posterior (walkers, steps).
CHECK_WALKERS, CHECK_STEPS = 8, 100


@dataclass(frozen=True)
class Estimate:
    """A number with its standard error, in SI (``unit``)."""

    value: float
    error: float
    unit: str = "1"

    def to_dict(self) -> dict[str, Any]:
        return {"value": self.value, "error": self.error, "unit": self.unit}


@dataclass(frozen=True)
class PointPrediction:
    """The predictions at one setpoint under the posterior."""

    point: dict[str, float]
    p_sustained: Estimate
    mean_ssi: Estimate
    mean_rop: Estimate
    peak_top_torque: Estimate | None = None
    bit_speed: Any = None  # PropagatedDistribution of the pooled bit speed

    @property
    def wob(self) -> float:
        return self.point["wob"]

    @property
    def rpm(self) -> float:
        return self.point["omega_target"] / RPM

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "wob_N": self.wob,
            "omega_target_rad_s": self.point["omega_target"],
            "rpm": self.rpm,
            "p_sustained": self.p_sustained.to_dict(),
            "mean_ssi": self.mean_ssi.to_dict(),
            "mean_rop": self.mean_rop.to_dict(),
            "mean_rop_m_per_h": {
                "value": self.mean_rop.value * 3600.0,
                "error": self.mean_rop.error * 3600.0,
            },
        }
        if self.peak_top_torque is not None:
            out["peak_top_torque"] = self.peak_top_torque.to_dict()
        if self.bit_speed is not None:
            law = self.bit_speed
            levels = (0.05, 0.25, 0.5, 0.75, 0.95)
            out["bit_speed_law"] = {
                "unit": "rad/s",
                "mean": float(law.info["mean"]),
                "mean_error": float(law.info["mean_error"]),
                "quantiles": {f"{q:g}": float(law.quantile(q)) for q in levels},
                "atoms": {f"{a:g}": float(w) for a, w in dict(law.atoms).items()},
            }
        return out


@dataclass
class Advice:
    """What `advise` found (every number SI, every error one standard error).

    Attributes
    ----------
    source : str
        The record.
    steady : SteadyPart
        The part of the record used and what was left out.
    setpoint_note : str
        Where the current setpoint came from.
    calibration : CalibrationResult
    posterior : dict
        Per inferred parameter: mean, sd, 90 % credible interval; the chain's diagnostics.
    current, advised : PointPrediction
    feasible : bool
        False when no setpoint meets the risk and the limits (``advised`` is then the least
        risky one, `reason` says so).
    reason : str
    rop_gain : Estimate
        ``E[ROP](advised) / E[ROP](current) - 1``.
    map : StabilityMap
        Under the posterior, with the ``mean_rop`` field.
    safe_wob : SafeEdge
        The largest safe WOB at each speed (band included).
    risk : float
    limits : dict
    warnings : list of str
    timings : dict
        Seconds per step.
    """

    source: str
    steady: SteadyPart
    setpoint_note: str
    calibration: Any
    posterior: dict[str, Any]
    current: PointPrediction
    advised: PointPrediction
    feasible: bool
    reason: str
    rop_gain: Estimate
    map: Any
    safe_wob: Any
    risk: float
    limits: dict[str, float]
    record: SurfaceRecord | None = None
    posterior_draws: Any = None
    warnings: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    #: Digest of every input of the advice (`advise`'s cache key), None when it was computed
    #: without the cache: the key of its page's and netCDF's cache entries.
    content_key: str | None = field(default=None, repr=False, compare=False)

    def sentence(self) -> str:
        """The terminal's one sentence."""
        c, a = self.current, self.advised
        head = (
            f"at {c.wob / 1e3:.0f} kN / {c.rpm:.0f} rpm: P(sustained stick-slip) "
            f"{c.p_sustained.value:.2f} ± {c.p_sustained.error:.2f}"
        )
        gain = f"ROP {self.rop_gain.value:+.0%} ± {self.rop_gain.error:.0%}"
        pa = f"P {a.p_sustained.value:.2f} ± {a.p_sustained.error:.2f}"
        if not self.feasible:
            return (
                f"{head}; no setpoint keeps P + band <= {self.risk:g}: least risky "
                f"{a.wob / 1e3:.0f} kN / {a.rpm:.0f} rpm: {pa}, {gain}"
            )
        return f"{head}; advise {a.wob / 1e3:.0f} kN / {a.rpm:.0f} rpm: {pa}, {gain}"

    def to_dict(self) -> dict[str, Any]:
        """Every number, JSON-ready."""
        return {
            "sentence": self.sentence(),
            "record": self.source,
            "steady_part": self.steady.to_dict(),
            "setpoint_note": self.setpoint_note,
            "posterior": self.posterior,
            "current": self.current.to_dict(),
            "advised": self.advised.to_dict(),
            "feasible": self.feasible,
            "reason": self.reason,
            "rop_gain": self.rop_gain.to_dict(),
            "risk": self.risk,
            "band": "P + 2 standard errors (the map's WINDOW_SIGMAS)",
            "limits": self.limits,
            "largest_safe_wob": self.safe_wob.rows(),
            "error_convention": "one standard error",
            "warnings": list(self.warnings),
            "timings_s": self.timings,
        }

    def to_xarray(self) -> Any:
        """The map's fields and the safe-WOB table as one ``xarray.Dataset`` (SI, units)."""
        import xarray as xr

        ds = self.map.to_xarray()
        edge = self.safe_wob
        ds = ds.assign(
            largest_safe_wob=xr.DataArray(
                np.asarray(edge.largest, dtype=float),
                dims=("safe_speed",),
                coords={"safe_speed": np.asarray(edge.values, dtype=float)},
                attrs={"units": "N", "long_name": "largest WOB with P + band <= risk"},
            ),
            largest_safe_wob_error=xr.DataArray(
                np.asarray(edge.error, dtype=float),
                dims=("safe_speed",),
                attrs={"units": "N", "long_name": "standard error of the largest safe WOB"},
            ),
        )
        ds["safe_speed"].attrs.update({"units": edge.along_units, "long_name": edge.along})
        ds.attrs.update(
            {
                "sentence": self.sentence(),
                "risk": self.risk,
                "current_wob_N": self.current.wob,
                "current_omega_target_rad_s": self.current.point["omega_target"],
                "advised_wob_N": self.advised.wob,
                "advised_omega_target_rad_s": self.advised.point["omega_target"],
                "feasible": int(self.feasible),
                "rop_gain": self.rop_gain.value,
                "rop_gain_error": self.rop_gain.error,
            }
        )
        return ds

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write ``.json`` (every number), ``.nc`` (netCDF of `to_xarray`) or ``.html`` (the
        rig's page, `write_page`), by the extension."""
        p = Path(path)
        suffix = p.suffix.lower()
        if suffix == ".json":
            return write_json(self.to_dict(), p)
        if suffix == ".nc":
            return self._produced(p, lambda q: write_netcdf(self.to_xarray(), q))
        if suffix in (".html", ".htm"):
            from uqdrill.advise._page import write_page

            return self._produced(p, lambda q: write_page(self, q))
        raise AdviseError(f"cannot write {p.name}: advise writes .json, .nc or .html")

    def _produced(self, path: Path, write: Any) -> Path:
        """Write ``path`` by ``write(path)``; of an advice with a `content_key`, the bytes are
        kept in the cache (`uqdrill._cache.produced`) and written from there next time."""
        import uqdrill._cache as _cache

        if self.content_key is None or not _cache.enabled():
            write(path)
            return path
        from importlib.metadata import version

        key = {
            "advice": self.content_key,
            "suffix": path.suffix.lower(),
            "matplotlib": version("matplotlib"),
            "code": _cache.source_digest(
                "uqdrill.advise._advise", "uqdrill.advise._page", "uqdrill._figures", "uqdrill._io"
            ),
        }

        def make() -> bytes:
            write(path)
            return path.read_bytes()

        data = _cache.produced("advice-output", key, make, fmt=ADVICE_FORMAT)
        if not path.exists() or path.read_bytes() != data:
            path.write_bytes(data)
        return path

    def figures(self) -> dict[str, Any]:
        """The page's figures (matplotlib, Agg canvas) by name: ``record``, ``posterior``,
        ``risk_map``, ``rop_map``."""
        from uqdrill.advise._page import figures

        return figures(self)

    def _repr_html_(self) -> str:
        from uqdrill.advise._page import summary_table

        return summary_table(self)


def _check_speed_limits(space: Any, min_rpm: float | None, max_rpm: float | None) -> None:
    """Refuse speed limits (rpm) that no speed of the database meets, or that contradict."""
    axis = space.axis("omega_target")
    lo, hi = axis.lo / RPM, axis.hi / RPM
    if min_rpm is not None and not float(min_rpm) <= hi:
        raise AdviseError(
            f"min_rpm = {float(min_rpm):g} rpm lies above the database's highest speed "
            f"({hi:.4g} rpm): no setpoint can meet it; give a lower minimum speed"
        )
    if max_rpm is not None and not float(max_rpm) >= lo:
        raise AdviseError(
            f"max_rpm = {float(max_rpm):g} rpm lies below the database's lowest speed "
            f"({lo:.4g} rpm): no setpoint can meet it; give a higher maximum speed"
        )
    if min_rpm is not None and max_rpm is not None and float(min_rpm) > float(max_rpm):
        raise AdviseError(
            f"min_rpm = {float(min_rpm):g} rpm is above max_rpm = {float(max_rpm):g} rpm: swap them"
        )


def _database(db: Any) -> Any:
    from uqdrill.sweep import SweepDatabase

    if db is None:
        return SweepDatabase(data_dir() / DEFAULT_DATABASE)
    if isinstance(db, str | os.PathLike):
        return SweepDatabase(db)
    return db


def _check_risk(risk: float) -> float:
    if isinstance(risk, bool) or not isinstance(risk, int | float) or not 0.0 < risk < 1.0:
        raise AdviseError(f"risk must be a probability strictly between 0 and 1, got {risk!r}")
    return float(risk)


def _setpoint(
    space: Any, given: Mapping[str, float] | None, rig: RigRecord, part: SteadyPart
) -> tuple[dict[str, float], str]:
    given = dict(given or {})
    notes = []
    if "rpm" in given:
        given["omega_target"] = float(given.pop("rpm")) * RPM
    point: dict[str, float] = {}
    for name in ("wob", "omega_target"):
        if name not in space.names:
            raise AdviseError(
                f"the database's axes are {', '.join(space.names)}: advise needs a database "
                "over the WOB ('wob') and the top-drive speed ('omega_target')"
            )
    if "wob" in given:
        point["wob"] = float(given["wob"])
        notes.append("WOB as given")
    elif rig.wob is not None:
        keep = (rig.record.t >= part.t0 - 1e-9) & (rig.record.t <= part.t1 + 1e-9)
        point["wob"] = float(np.median(rig.wob[keep]))
        notes.append("WOB the record's median over its steady part")
    else:
        raise AdviseError(
            "the record does not say its weight on bit: give the current setpoint's WOB "
            "(--wob 100kN, or setpoint={'wob': 1e5} in Python)"
        )
    if "omega_target" in given:
        point["omega_target"] = float(given["omega_target"])
        notes.append("top-drive speed as given")
    else:
        point["omega_target"] = float(part.level)
        notes.append(
            "top-drive speed the record's mean over its steady part (under stick-slip the "
            "mean runs below the setpoint: give --rpm when it is known)"
        )
    for name, value in point.items():
        axis = space.axis(name)
        if not axis.lo - 1e-9 * abs(axis.lo) <= value <= axis.hi + 1e-9 * abs(axis.hi):
            raise AdviseError(
                f"the current setpoint's {name} = {value:.6g} {axis.units} lies outside the "
                f"database's range [{axis.lo:.6g}, {axis.hi:.6g}] {axis.units}; use a database "
                "that covers it"
            )
    return point, "; ".join(notes)


def _estimate(out: Any, flag: bool, unit: str) -> Estimate:
    info = out.info
    if flag:
        return Estimate(float(info["probability"]), float(info["probability_error"]), "1")
    return Estimate(float(info["mean"]), float(info["mean_error"]), unit)


def predict_at(
    db: Any, law: Any, point: Mapping[str, float], *, torque: bool = False, law_out: bool = True
) -> PointPrediction:
    """The predictions at ``point`` under ``law`` (`uqdrill.uq.propagate`, the map's
    surrogates)."""
    from uqdrill.uq import PooledChannel, propagate

    opts: dict[str, Any] = {"design_point": dict(point), "truncate": True, "mass_tol": 0.999}
    p = _estimate(propagate(db, law, "sustained_stick_slip", **opts), True, "1")
    ssi = _estimate(propagate(db, law, "ssi", **opts), False, "1")
    rop = _estimate(propagate(db, law, "rop", **opts), False, "m/s")
    peak = None
    if torque:
        peak = _estimate(propagate(db, law, "peak_top_torque", **opts), False, "N m")
    speed = propagate(db, law, PooledChannel("bit_speed"), **opts) if law_out else None
    return PointPrediction(dict(point), p, ssi, rop, peak, speed)


def _posterior(result: Any) -> tuple[Any, Any, dict[str, Any]]:
    """``(draws (n, d), law, summary)`` of the posterior: in one parameter from the exact grid
    posterior (`N_DRAWS` stratified quantiles), else from the chain."""
    from uqdrill.calibrate import posterior_joint_law
    from uqdrill.uq import JointLaw, law_from_samples

    names = list(result.param_names)
    if result.grid is not None:
        levels = (np.arange(N_DRAWS) + 0.5) / N_DRAWS
        draws = np.asarray(result.grid.quantile(levels), dtype=float).reshape(-1, 1)
        lo, hi = (float(v) for v in result.prior.bounds[0])
        law = JointLaw({names[0]: law_from_samples(draws[:, 0], lower=lo, upper=hi)})
        method = (
            f"grid posterior on {result.grid.x.size} points (exact in one parameter); the "
            "MCMC chain only cross-checks it"
        )
    else:
        draws = np.asarray(result.thinned(N_DRAWS), dtype=float)
        law = posterior_joint_law(result)
        method = "MCMC (emcee), thinned"
    out: dict[str, Any] = {"method": method}
    for j, name in enumerate(names):
        col = draws[:, j]
        out[name] = {
            "mean": float(col.mean()),
            "sd": float(col.std(ddof=1)),
            "ci90": [float(np.quantile(col, 0.05)), float(np.quantile(col, 0.95))],
        }
    diag = getattr(result.mcmc, "diagnostics", None)
    if callable(diag):
        diag = diag()
    if isinstance(diag, Mapping):
        out["mcmc_diagnostics"] = {k: v for k, v in diag.items() if np.isscalar(v)}
    out["fit_p_value"] = float(result.fit_p_value)
    return draws, law, out


def advise(
    record: SurfaceRecord | RigRecord | str | os.PathLike[str],
    db: Any = None,
    *,
    setpoint: Mapping[str, float] | None = None,
    risk: float = 0.1,
    max_torque: float | None = None,
    min_rpm: float | None = None,
    max_rpm: float | None = None,
    window: tuple[float | None, float | None] | None = None,
    columns: Mapping[str, str] | None = None,
    units: Mapping[str, str] | None = None,
    grid: int = 60,
    n_walkers: int = 32,
    n_steps: int = 1500,
    random_state: int = 0,
) -> Advice:
    """The fastest safe setpoint under the friction a rig record implies.

    Parameters
    ----------
    record
        A `uqdrill.calibrate.SurfaceRecord`, a `RigRecord` or a file: CSV or HDF5
        (`uqdrill.calibrate.read_record`) or LAS (`read_las_record`).
    db
        An N-D sweep database over the friction (uncertain) and ``wob`` and ``omega_target``
        (design); default the shipped ``envelope_sweep.h5``.
    setpoint
        The current setpoint, SI: ``{"wob": N, "omega_target": rad/s}`` (or ``"rpm"``);
        default the record's WOB curve if it has one and its mean top speed.
    risk
        The largest acceptable P(sustained stick-slip) plus its band, in (0, 1).
    max_torque
        Top-drive torque limit (N m) on the peak (99 % quantile) torque plus its band.
    min_rpm, max_rpm
        Limits of the top-drive speed (rpm).
    window
        The record's part to use (s); default `steady_part`'s.
    columns, units
        The record file's own channel names and units (``{"top_speed": "RPM"}``).
    grid
        Points per axis of the map searched (refined four times per axis by the search).
    n_walkers, n_steps, random_state
        The posterior's sampler (`uqdrill.calibrate.calibrate`).
    """
    start = time.perf_counter()
    risk = _check_risk(risk)
    if isinstance(grid, bool) or not isinstance(grid, int) or grid < 8:
        raise AdviseError(f"grid must be an integer >= 8, got {grid!r}")
    if isinstance(record, str | os.PathLike):
        rig = read_rig_record(record, columns=columns, units=units)
    elif isinstance(record, RigRecord):
        rig = record
    else:
        rig = RigRecord(record)
    database = _database(db)
    settings: dict[str, Any] = {
        "setpoint": setpoint,
        "risk": risk,
        "max_torque": max_torque,
        "min_rpm": min_rpm,
        "max_rpm": max_rpm,
        "window": window,
        "grid": grid,
        "n_walkers": n_walkers,
        "n_steps": n_steps,
        "random_state": random_state,
    }
    key = None if _ADVICE["off"] else _advice_key(rig, database, settings)
    if key is None:
        return _advise(rig, database, start, **settings)
    import uqdrill._cache as _cache

    hit = _cache.load("advice", key, ADVICE_FORMAT, check=lambda a: isinstance(a, Advice))
    if isinstance(hit, Advice):
        hit.map._boundary_fn = _LazyAdviceBoundary(rig, database, settings)
        hit.timings = {"read_from_cache": time.perf_counter() - start}
        hit.timings["total"] = hit.timings["read_from_cache"]
        hit.content_key = _digest(key)
        return hit
    advice = _advise(rig, database, start, **settings)
    boundary = advice.map._boundary_fn
    advice.map._boundary_fn = None  # a closure over the surrogates: not kept
    try:
        _cache.store("advice", key, ADVICE_FORMAT, advice)
    finally:
        advice.map._boundary_fn = boundary
    advice.content_key = _digest(key)
    return advice


#: Version of a cached advice and its output files (with the package version, the code).
ADVICE_FORMAT = "advice-1"
#: ``off``: `advise` neither reads nor writes cached advice.
_ADVICE = {"off": False}
#: The modules whose code computes an advice (their source is in its cache key).
_ADVICE_CODE = (
    "uqdrill.advise._advise",
    "uqdrill.advise._optimize",
    "uqdrill.advise._steady",
    "uqdrill.advise._las",
    "uqdrill.calibrate._calibrate",
    "uqdrill.calibrate._posterior",
    "uqdrill.calibrate._likelihood",
    "uqdrill.calibrate._nd",
    "uqdrill.calibrate._stats",
    "uqdrill.calibrate._record",
    "uqdrill.maps._map",
    "uqdrill.maps._models",
    "uqdrill.maps._safe",
    "uqdrill.uq._nd",
    "uqdrill.uq._propagate",
    "uqdrill.uq._propagate_nd",
    "uqdrill.uq._quadrature",
    "uqdrill.uq._joint",
    "uqdrill.uq._plaingp",
    "uqdrill.uq._fastgp",
    "uqdrill.uq._prefit",
    "uqdrill.uq.surrogates",
)


def _digest(key: Mapping[str, Any]) -> str:
    import hashlib
    import json

    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:40]


def _advice_key(
    rig: RigRecord, database: Any, settings: Mapping[str, Any]
) -> dict[str, Any] | None:
    """The cache key of an advice: a content hash of the record (its every array and note),
    the database's content, every setting (the seed an integer) and the code; None when the
    cache is off, the database has no content identity or an input cannot be hashed."""
    import hashlib
    import pickle

    import uqdrill._cache as _cache

    seed = settings["random_state"]
    if not _cache.enabled() or isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        return None
    ident = _cache.database_identity(database)
    if ident is None:
        return None
    try:
        blob = pickle.dumps(rig, protocol=pickle.HIGHEST_PROTOCOL)
    except (pickle.PicklingError, TypeError, AttributeError):
        return None
    return {
        "record": hashlib.sha256(blob).hexdigest(),
        "database": ident,
        "settings": {k: repr(v) for k, v in sorted(settings.items())},
        "code": _cache.source_digest(*_ADVICE_CODE),
    }


class _LazyAdviceBoundary:
    """The deterministic boundary of the map of an advice read from the cache: the advice is
    computed again (its surrogates and map from the cache) on the first call."""

    def __init__(self, rig: RigRecord, database: Any, settings: dict[str, Any]) -> None:
        self.args = (rig, database, settings)
        self.fn: Any = None

    def __call__(self, axis: str, value: float, line: Any) -> Any:
        if self.fn is None:
            rig, database, settings = self.args
            self.fn = _advise(rig, database, time.perf_counter(), **settings).map._boundary_fn
        return self.fn(axis, value, line)


def _advise(
    rig: RigRecord,
    database: Any,
    start: float,
    *,
    setpoint: Mapping[str, float] | None,
    risk: float,
    max_torque: float | None,
    min_rpm: float | None,
    max_rpm: float | None,
    window: tuple[float | None, float | None] | None,
    grid: int,
    n_walkers: int,
    n_steps: int,
    random_state: int,
) -> Advice:
    from uqdrill.calibrate import calibrate
    from uqdrill.maps import WINDOW_SIGMAS, stability_map

    timings: dict[str, float] = {}
    rec = rig.record
    space = database.space
    _check_speed_limits(space, min_rpm, max_rpm)  # before the work: no setpoint could meet them
    params = getattr(database, "params", None)
    settle = float(params.analysis.analysis_start) if params is not None else 20.0
    part = steady_part(rec, settle=settle, window=window)
    point, note = _setpoint(space, setpoint, rig, part)
    timings["record"] = time.perf_counter() - start

    t = time.perf_counter()
    friction = [n for n in space.names if n not in ("wob", "omega_target")]
    one = len(friction) == 1
    result = calibrate(
        database,
        rec.window(part.t0, part.t1),
        fixed=point,
        infer=friction,
        # one parameter: the exact grid posterior is what advise reads, the chain only
        # cross-checks it (a short one); several: the chain is the posterior
        n_walkers=min(n_walkers, CHECK_WALKERS) if one else n_walkers,
        n_steps=min(n_steps, CHECK_STEPS) if one else n_steps,
        max_steps=min(n_steps, CHECK_STEPS) if one else None,
        random_state=random_state,
    )
    draws, law, posterior = _posterior(result)
    timings["calibrate"] = time.perf_counter() - t
    warnings = [
        f"calibration: {w}"
        for w in getattr(result, "warnings", [])
        if not (result.grid is not None and w.startswith("MCMC: "))
    ]
    t = time.perf_counter()
    torque = max_torque is not None
    current = predict_at(database, law, point, torque=torque)
    timings["current"] = time.perf_counter() - t

    t = time.perf_counter()
    fields: tuple[str, ...] = _FIELDS + (("peak_top_torque",) if torque else ())
    grid_spec = {"wob": int(grid), "omega_target": int(grid)}
    m = stability_map(database, law, fields, grid=grid_spec, truncate=True, mass_tol=0.999)
    timings["map"] = time.perf_counter() - t

    t = time.perf_counter()
    first = m.x_axis == "wob"

    def oriented(a: Any) -> Any:
        a = np.asarray(a, dtype=float)
        return a if first else a.T

    wob_values = m.x if first else m.y
    speed_values = m.y if first else m.x
    limits: dict[str, Any] = {}
    limit_values: dict[str, float] = {}
    gw, gs = np.meshgrid(wob_values, speed_values, indexing="ij")
    if max_torque is not None:
        peak = oriented(m.fields["peak_top_torque"]) + WINDOW_SIGMAS * oriented(
            m.fields["peak_top_torque_error"]
        )
        limits["the top-drive torque limit"] = peak <= float(max_torque)
        limit_values["max_torque_N_m"] = float(max_torque)
    if min_rpm is not None:
        limits["the minimum speed"] = gs >= float(min_rpm) * RPM - 1e-12
        limit_values["min_rpm"] = float(min_rpm)
    if max_rpm is not None:
        limits["the maximum speed"] = gs <= float(max_rpm) * RPM + 1e-12
        limit_values["max_rpm"] = float(max_rpm)
    choice: Choice = best_setpoint(
        wob_values,
        speed_values,
        oriented(m.fields["p_sustained"]),
        oriented(m.fields["p_sustained_error"]),
        oriented(m.fields["mean_rop"]),
        risk=risk,
        sigmas=WINDOW_SIGMAS,
        limits=limits,
    )
    advised_point = {"wob": choice.x, "omega_target": choice.y}
    advised = predict_at(database, law, advised_point, torque=torque, law_out=False)
    p_band = advised.p_sustained.value + WINDOW_SIGMAS * advised.p_sustained.error
    if choice.feasible and p_band > risk + 0.01:
        warnings.append(
            f"at the advised setpoint propagate's P + band ({p_band:.3f}) "
            f"exceeds the risk {risk:g} by more than the map's quadrature difference"
        )
    r0, r1 = current.mean_rop, advised.mean_rop
    gain = r1.value / r0.value - 1.0 if r0.value > 0 else math.nan
    gain_err = (
        (r1.value / r0.value) * math.hypot(r1.error / r1.value, r0.error / r0.value)
        if r0.value > 0 and r1.value > 0
        else math.nan
    )
    edge = m.largest_safe_wob(risk, include_band=True)
    timings["advise"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - start
    if part.duration < 60.0:
        warnings.append(
            f"the steady part lasts {part.duration:.0f} s: the posterior is as wide as a short "
            "record allows"
        )
    return Advice(
        source=rec.source or "record",
        steady=part,
        setpoint_note=note,
        calibration=result,
        posterior=posterior,
        posterior_draws=draws,
        current=current,
        advised=advised,
        feasible=choice.feasible,
        reason=choice.reason,
        rop_gain=Estimate(gain, gain_err, "1"),
        map=m,
        safe_wob=edge,
        risk=risk,
        limits=limit_values,
        record=rec,
        warnings=warnings,
        timings=timings,
    )
