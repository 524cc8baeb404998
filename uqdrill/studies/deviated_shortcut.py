"""Where 3-D matters (issue 21, section 4): the Cosserat model against the engineer's torsional
shortcut with the wall friction lumped from the soft string (`uqdrill.studies._torsional`).

The case: the paper's string and setpoint (100 kN, 100 rpm) in a 3 000 m J well (kickoff
500 m, build 3 deg/30 m, tangent inclination 0-90 deg), wall friction 0.1-0.4, wall stiffness
2e6 N/m^2, the bit laterally free, the Tucker-Wang law at F = WOB in both models (so that the
comparison isolates the wall contact), the core's default numerics. Computed:

- the stick-slip threshold in a1 (the a1 below which stick-slip is sustained: a stick phase in
  the last quarter of the 20-100 s window) of both models by bisection in log a1: the shortcut
  for every case at once (a batch), the Cosserat model from a bracket about the shortcut's
  threshold, both ends checked and widened until they hold the flip;
- under the paper's lognormal law of a1 (mean 3.429 mm/s, sd 0.8915 mm/s), at the law's
  equal-probability nodes (stratum midpoints), the laws of the mean surface torque and mean
  bit speed on the window: mean, sd, 10/50/90 % quantiles with bootstrap errors;
- for every Cosserat run the wall-contact force, the largest radial offset, the whirl rate of
  the lateral offset at the monitor depths, and per case the soft string's contact force and
  its sinusoidal-buckling check (Dawson & Paslay against the soft string's compression).

:func:`run_study` writes the JSON as it goes and skips what the file already holds, so that a
kill loses at most one case.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import uqdrill.params as _params
import uqdrill.simulation as _simulation
import uqdrill.studies._torsional as _tor

__all__ = [
    "A1_LAW",
    "FRICTIONS",
    "INCLINATIONS_DEG",
    "LAW_FRICTIONS",
    "LAW_INCLINATIONS_DEG",
    "case_key",
    "case_parameters",
    "law_nodes",
    "run_study",
    "soft_string_diagnostics",
]

INCLINATIONS_DEG = (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0)
FRICTIONS = (0.1, 0.2, 0.3, 0.4)
LAW_INCLINATIONS_DEG = (0.0, 30.0, 60.0, 90.0)
LAW_FRICTIONS = (0.1, 0.25, 0.4)
#: The paper's lognormal law of a1 (m/s): mean and standard deviation.
A1_LAW = (3.429e-3, 0.8915e-3)
#: Within this relative difference the shortcut "agrees".
AGREEMENT = 0.05
WALL_STIFFNESS = 2.0e6
#: The shortcut's bisection: bracket (m/s) and steps in log a1 (16^(1/2^10) - 1 = 0.27 %).
SHORTCUT_BRACKET = (0.5e-3, 8.0e-3)
SHORTCUT_STEPS = 10
#: The Cosserat bisection: bracket about the shortcut's threshold, widening factor, steps.
COSSERAT_HALF_WIDTH = 1.15
COSSERAT_STEPS = 5
COSSERAT_MAX_WIDEN = 4
N_LAW = 12
#: Cases whose shortcut threshold is bisected again at half the step.
STEP_CHECK_CASES = ((0.0, 0.1), (60.0, 0.4), (90.0, 0.4))
N_BOOTSTRAP = 2000
SEED = 2026
RPM = 30.0 / math.pi


def case_key(inc_deg: float, mu: float) -> str:
    """``"inc60_mu0.25"``: the key of a case in the JSON."""
    return f"inc{inc_deg:g}_mu{mu:g}"


def case_parameters(inc_deg: float, mu: float, *, t_end: float = 100.0) -> Any:
    """The paper's string and setpoint in the J well at tangent inclination ``inc_deg``."""
    p = _params.paper_parameters()
    return p.replace(
        well={
            "shape": "J",
            "kickoff_depth": 500.0,
            "build_rate": 3.0 * _params.DEG_PER_30M,
            "tangent_inclination": math.radians(inc_deg),
        },
        borehole={"wall_friction": mu, "wall_stiffness": WALL_STIFFNESS},
        bit={"lateral": "free"},
        bit_torque={"force_source": "wob"},
        numerics={"t_end": t_end},
    )


def law_nodes(n: int = N_LAW) -> NDArray[np.float64]:
    """Equal-probability nodes of the paper's lognormal law of a1 (m/s): its quantiles at the
    stratum midpoints ``(k + 1/2) / n``."""
    from scipy.stats import lognorm

    mean, sd = A1_LAW
    s2 = math.log(1.0 + (sd / mean) ** 2)
    law = lognorm(s=math.sqrt(s2), scale=mean / math.sqrt(1.0 + (sd / mean) ** 2))
    u = (np.arange(n) + 0.5) / n
    out: NDArray[np.float64] = law.ppf(u)
    return out


def soft_string_diagnostics(params: Any) -> dict[str, Any]:
    """The soft string on bottom at the WOB: total wall contact force, surface torque share of
    the wall, and the sinusoidal-buckling check of its compression (Dawson & Paslay)."""
    ss = _params.soft_string_of(params, on_bottom=True, element_length=1.0)
    s = params.string
    weight = s.density * s.area * s.gravity
    mid = 0.5 * (ss.md[1:] + ss.md[:-1])
    inc = params.well_path().inclination_at(mid)
    critical = _params.sinusoidal_buckling_load(
        s.youngs_modulus, s.second_moment, weight, inc, params.borehole.clearance
    )
    compression = -0.5 * (ss.tension[1:] + ss.tension[:-1])
    buckled = compression > critical
    dl = np.diff(ss.md)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(critical > 0.0, compression / critical, np.inf)
    ratio = np.where(compression > 0.0, ratio, 0.0)
    # where the compression is largest relative to the critical load (outside vertical parts)
    inclined = inc > math.radians(1.0)
    return {
        "contact_force": float(np.sum(ss.normal_force)),
        "wall_torque": float(params.borehole.wall_friction * s.r_ext * np.sum(ss.normal_force)),
        "buckled_length": float(np.sum(dl[buckled])),
        "buckled_length_inclined": float(np.sum(dl[buckled & inclined])),
        "max_compression_over_critical_inclined": float(np.max(ratio[inclined]))
        if np.any(inclined)
        else 0.0,
        "compressed_length": float(np.sum(dl[compression > 0.0])),
    }


def _whirl_rate(res: Any, window: tuple[float, float]) -> list[float]:
    """Net revolutions per second of the lateral offset about the centreline at each monitor
    depth over the window (forward positive): rolling of the pipe round the hole."""
    w = (res.t >= window[0]) & (res.t <= window[1])
    x, y = res["lateral_x"][w], res["lateral_y"][w]
    ang = np.unwrap(np.arctan2(y, x), axis=0)
    span = float(res.t[w][-1] - res.t[w][0])
    return [float(v) for v in (ang[-1] - ang[0]) / (2.0 * math.pi * span)]


def _cosserat_run(params: Any, a1: float) -> dict[str, Any]:
    """One Cosserat run's flags and diagnostics; a failed run is ``{"a1", "failed"}``."""
    t0 = time.perf_counter()
    try:
        res = _simulation.simulate(params, a1=a1)
    except _simulation.SimulationError as exc:
        return {"a1": float(a1), "failed": str(exc), "wall_s": time.perf_counter() - t0}
    an = params.analysis
    w = res.t >= an.analysis_start
    window = (an.analysis_start, float(res.t[-1]))
    return {
        "a1": float(a1),
        "sustained": _tor.sustained(res.stick),
        "stick_slip": bool(res.stick.stick_slip),
        "ssi": float(res.stick.ssi),
        "mean_top_torque": float(np.mean(res["top_torque"][w])),
        "mean_bit_speed_rpm": float(np.mean(res["bit_speed"][w]) * RPM),
        "mean_wall_contact_force": float(np.mean(res["wall_contact_force"][w])),
        "max_radial_offset": float(np.max(res["max_radial_offset"][w])),
        "max_penetration": float(res.max_penetration),
        "whirl_rev_per_s": _whirl_rate(res, window),
        "n_steps": int(res.n_steps),
        "wall_s": time.perf_counter() - t0,
        "message": res.message,
    }


def _shortcut_summary(r: Any) -> dict[str, Any]:
    w = r.t >= r.stick.window[0]
    return {
        "a1": float(r.a1),
        "sustained": bool(r.sustained),
        "stick_slip": bool(r.stick.stick_slip),
        "ssi": float(r.stick.ssi),
        "mean_top_torque": float(np.mean(r["top_torque"][w])),
        "mean_bit_speed_rpm": float(np.mean(r["bit_speed"][w]) * RPM),
        "mean_wall_torque": float(np.mean(r["wall_torque"][w])),
    }


def _batched(
    strings: Sequence[Any],
    a1: Sequence[float],
    params: Any,
    batch: int = 28,
    dt: float = _tor.DEFAULT_DT,
) -> list[Any]:
    """Shortcut runs in batches of ``batch`` (the cost per run grows past it)."""
    out: list[Any] = []
    num, an = params.numerics, params.analysis
    for k in range(0, len(strings), batch):
        out += _tor.simulate_torsional_batch(
            list(strings[k : k + batch]),
            list(a1[k : k + batch]),
            t_end=num.t_end,
            dt=dt,
            output_dt=num.output_dt,
            rho_inf=num.rho_inf,
            analysis_start=an.analysis_start,
            stick_threshold=an.stick_threshold,
        )
    return out


def shortcut_thresholds(
    cases: Sequence[tuple[float, float]],
    *,
    steps: int = SHORTCUT_STEPS,
    t_end: float = 100.0,
    dt: float = _tor.DEFAULT_DT,
    redistributed: bool = False,
) -> dict[str, dict[str, Any]]:
    """Bisect the shortcut's threshold of every case at once (one batch per step).

    ``redistributed``: the wall torques divided by ``sqrt(1 + mu^2)``, the share of the soft
    string's contact force a rotating Cosserat string puts into the normal force (DESIGN.md,
    "Deviated wells"): the shortcut corrected for that one effect.
    """
    ps = [case_parameters(i, m, t_end=t_end) for i, m in cases]
    strings = [_tor.torsional_string(p) for p in ps]
    if redistributed:
        strings = [
            dataclasses.replace(s, wall_torque=s.wall_torque / math.sqrt(1.0 + m * m))
            for s, (_, m) in zip(strings, cases, strict=True)
        ]
    lo = np.full(len(cases), SHORTCUT_BRACKET[0])
    hi = np.full(len(cases), SHORTCUT_BRACKET[1])
    runs: list[list[dict[str, Any]]] = [[] for _ in cases]

    def flags(a1: NDArray[np.float64]) -> NDArray[np.bool_]:
        res = _batched(strings, list(a1), ps[0], dt=dt)
        for k, r in enumerate(res):
            runs[k].append(_shortcut_summary(r))
        return np.array([r.sustained for r in res])

    ok = flags(lo) & ~flags(hi)
    for _ in range(steps):
        mid = np.sqrt(lo * hi)
        f = flags(mid)
        lo = np.where(f, mid, lo)
        hi = np.where(f, hi, mid)
    out = {}
    for k, (inc, mu) in enumerate(cases):
        out[case_key(inc, mu)] = {
            "bracket": [float(lo[k]), float(hi[k])],
            "threshold": float(math.sqrt(lo[k] * hi[k])) if ok[k] else None,
            "bracket_holds_flip": bool(ok[k]),
            "runs": runs[k],
            "wall_torque_lumped": float(np.sum(strings[k].wall_torque)),
        }
    return out


def cosserat_threshold(params: Any, guess: float, *, steps: int = COSSERAT_STEPS) -> dict[str, Any]:
    """Bisect the Cosserat model's threshold in log a1 from ``guess / 1.15 ... guess * 1.15``,
    widening an end (by the same factor) until the bracket holds the flip."""
    runs: list[dict[str, Any]] = []

    class _Failed(Exception):
        pass

    def flag(a1: float) -> bool:
        r = _cosserat_run(params, a1)
        runs.append(r)
        if "failed" in r:
            raise _Failed(r["failed"])
        return bool(r["sustained"])

    lo, hi = guess / COSSERAT_HALF_WIDTH, guess * COSSERAT_HALF_WIDTH
    held = True
    failure = None
    try:
        for _ in range(COSSERAT_MAX_WIDEN):
            if flag(lo):
                break
            hi, lo = lo, lo / COSSERAT_HALF_WIDTH**2
        else:
            held = False
        if held:
            for _ in range(COSSERAT_MAX_WIDEN):
                if not flag(hi):
                    break
                lo, hi = hi, hi * COSSERAT_HALF_WIDTH**2
            else:
                held = False
        if held:
            for _ in range(steps):
                mid = math.sqrt(lo * hi)
                if flag(mid):
                    lo = mid
                else:
                    hi = mid
    except _Failed as exc:
        held, failure = False, str(exc)
    return {
        "bracket": [lo, hi],
        "threshold": math.sqrt(lo * hi) if held else None,
        "bracket_holds_flip": held,
        "failure": failure,
        "runs": runs,
    }


def _bootstrap(values: NDArray[np.float64], rng: np.random.Generator) -> dict[str, Any]:
    """Mean, sd and 10/50/90 % quantiles of equally weighted values, each with its bootstrap
    standard error (the nodes resampled with replacement)."""

    def stats(v: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.array(
            [np.mean(v), np.std(v, ddof=1), *np.quantile(v, [0.1, 0.5, 0.9], method="linear")]
        )

    idx = rng.integers(0, values.size, size=(N_BOOTSTRAP, values.size))
    boot = np.array([stats(values[i]) for i in idx])
    est = stats(values)
    err = np.std(boot, axis=0, ddof=1)
    names = ("mean", "sd", "q10", "q50", "q90")
    return {
        n: {"value": float(e), "error": float(s)} for n, e, s in zip(names, est, err, strict=True)
    }


def law_case(inc: float, mu: float, *, n: int = N_LAW, t_end: float = 100.0) -> dict[str, Any]:
    """Both models at the law's nodes: the runs and the statistics of the mean surface torque
    and mean bit speed."""
    p = case_parameters(inc, mu, t_end=t_end)
    a1 = law_nodes(n)
    short = [
        _shortcut_summary(r)
        for r in _batched([_tor.torsional_string(p)] * n, [float(a) for a in a1], p)
    ]
    cos = [_cosserat_run(p, float(a)) for a in a1]
    rng = np.random.default_rng(SEED)
    out: dict[str, Any] = {"a1": [float(a) for a in a1], "shortcut": short, "cosserat": cos}
    out["cosserat_failed"] = sum("failed" in r for r in cos)
    for name in ("mean_top_torque", "mean_bit_speed_rpm"):
        for model, runs in (("shortcut", short), ("cosserat", cos)):
            vals = np.array([r[name] for r in runs if "failed" not in r])
            out[f"{model}_{name}"] = _bootstrap(vals, rng)
    return out


def _write(path: Path, data: dict[str, Any]) -> None:
    """The file as it stands, with its summary of what is done (atomic replace)."""
    if "cosserat" in data.get("thresholds", {}):
        data["summary"] = _summarise(data)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=1))
    os.replace(tmp, path)


def _summarise(data: dict[str, Any]) -> dict[str, Any]:
    """Relative differences (shortcut / Cosserat - 1) and the within-5 % verdicts."""
    rows = []
    for key, c in data["thresholds"]["cosserat"].items():
        s = data["thresholds"]["shortcut"].get(key)
        if s is None or c["threshold"] is None or s["threshold"] is None:
            continue
        rows.append(
            {
                "case": key,
                "inclination_deg": c["inclination_deg"],
                "wall_friction": c["wall_friction"],
                "shortcut": s["threshold"],
                "cosserat": c["threshold"],
                "relative_difference": s["threshold"] / c["threshold"] - 1.0,
                # the Cosserat bracket's half width in log, relative
                "cosserat_bracket_rtol": math.sqrt(c["bracket"][1] / c["bracket"][0]) - 1.0,
            }
        )
        red = data["thresholds"].get("shortcut_redistributed", {}).get(key)
        if red and red.get("threshold") is not None:
            rows[-1]["redistributed"] = red["threshold"]
            rows[-1]["redistributed_relative_difference"] = red["threshold"] / c["threshold"] - 1.0
    laws = []
    for key, lc in data["laws"].items():
        row: dict[str, Any] = {
            "case": key,
            "inclination_deg": lc["inclination_deg"],
            "wall_friction": lc["wall_friction"],
        }
        for name in ("mean_top_torque", "mean_bit_speed_rpm"):
            for stat in ("mean", "sd", "q10", "q50", "q90"):
                s = lc[f"shortcut_{name}"][stat]["value"]
                c = lc[f"cosserat_{name}"][stat]["value"]
                row[f"{name}_{stat}_relative_difference"] = s / c - 1.0 if c != 0.0 else None
        laws.append(row)
    return {
        "agreement": AGREEMENT,
        "thresholds": rows,
        "laws": laws,
        "thresholds_within": sum(abs(r["relative_difference"]) <= AGREEMENT for r in rows),
        "thresholds_compared": len(rows),
    }


def run_study(
    out: str | os.PathLike[str],
    *,
    inclinations: Sequence[float] = INCLINATIONS_DEG,
    frictions: Sequence[float] = FRICTIONS,
    law_inclinations: Sequence[float] = LAW_INCLINATIONS_DEG,
    law_frictions: Sequence[float] = LAW_FRICTIONS,
    n_law: int = N_LAW,
    t_end: float = 100.0,
    shortcut_steps: int = SHORTCUT_STEPS,
    cosserat_steps: int = COSSERAT_STEPS,
    command: str = "",
    log: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Compute the study into the JSON file ``out``, resuming from what it already holds."""
    path = Path(out)
    data: dict[str, Any] = json.loads(path.read_text()) if path.exists() else {}
    setup = {
        "inclinations_deg": list(map(float, inclinations)),
        "frictions": list(map(float, frictions)),
        "law_inclinations_deg": list(map(float, law_inclinations)),
        "law_frictions": list(map(float, law_frictions)),
        "n_law": n_law,
        "t_end": t_end,
        "shortcut_steps": shortcut_steps,
        "cosserat_steps": cosserat_steps,
    }
    if data.get("setup") != setup:
        data = {"setup": setup}
    data["complete"] = False
    data.update(
        what="The stick-slip threshold in a1 and the laws of the mean surface torque and bit "
        "speed under the paper's a1 law, in a 3000 m J well (kickoff 500 m, build 3 deg/30 m) "
        "over tangent inclination and wall friction: the Cosserat model against the torsional "
        "shortcut with the wall friction lumped from the soft string",
        case={
            "string": "paper_parameters() (3000 m, 150 elements), 100 kN, 100 rpm",
            "well": "J, kickoff 500 m, build 3 deg/30 m, tangent inclination as the case",
            "wall_stiffness": WALL_STIFFNESS,
            "bit_lateral": "free",
            "force_source": "wob",
            "numerics": "the core's defaults (dt_max 0.03 s); the shortcut at a fixed step "
            f"{_tor.DEFAULT_DT} s with the core's rho_inf",
            "flag": "sustained stick-slip: a stick phase (|bit speed| < 3.5 rad/s) reaching the "
            "last quarter of the 20-100 s window",
            "a1_law": {"family": "lognormal", "mean": A1_LAW[0], "sd": A1_LAW[1]},
            "law_nodes": f"{n_law} equal-probability nodes (stratum midpoints)",
            "bootstrap": f"{N_BOOTSTRAP} resamples of the nodes, seed {SEED}",
        },
        command=command,
    )
    data.setdefault("thresholds", {})
    data.setdefault("laws", {})
    data.setdefault("soft_string", {})
    cases = [(float(i), float(m)) for i in inclinations for m in frictions]
    for inc, mu in cases:
        key = case_key(inc, mu)
        if key not in data["soft_string"]:
            diag = soft_string_diagnostics(case_parameters(inc, mu, t_end=t_end))
            data["soft_string"][key] = {"inclination_deg": inc, "wall_friction": mu, **diag}
    th = data["thresholds"]
    if "shortcut" not in th:
        t0 = time.perf_counter()
        th["shortcut"] = shortcut_thresholds(cases, steps=shortcut_steps, t_end=t_end)
        for (inc, mu), v in zip(cases, th["shortcut"].values(), strict=True):
            v.update(inclination_deg=inc, wall_friction=mu)
        th["shortcut_wall_s"] = time.perf_counter() - t0
        _write(path, data)
        log(f"shortcut thresholds: {th['shortcut_wall_s']:.0f} s")
    if "shortcut_half_step" not in th:
        # the shortcut's own step error: the threshold of three cases again at half the step
        check = [c for c in STEP_CHECK_CASES if c in cases] or cases[:1]
        half = shortcut_thresholds(check, steps=shortcut_steps, t_end=t_end, dt=_tor.DEFAULT_DT / 2)
        th["shortcut_half_step"] = {
            k: {"dt": _tor.DEFAULT_DT / 2, "threshold": v["threshold"], "bracket": v["bracket"]}
            for k, v in half.items()
        }
        _write(path, data)
        log("shortcut thresholds at half the step: done")
    th.setdefault("cosserat", {})
    for inc, mu in cases:
        key = case_key(inc, mu)
        if key in th["cosserat"]:
            continue
        guess = th["shortcut"][key]["threshold"] or A1_LAW[0]
        t0 = time.perf_counter()
        res = cosserat_threshold(case_parameters(inc, mu, t_end=t_end), guess, steps=cosserat_steps)
        res.update(inclination_deg=inc, wall_friction=mu, wall_s=time.perf_counter() - t0)
        th["cosserat"][key] = res
        _write(path, data)
        log(f"{key}: cosserat {res['threshold']}, shortcut {guess} ({res['wall_s']:.0f} s)")
    if "shortcut_redistributed" not in th:
        t0 = time.perf_counter()
        red = shortcut_thresholds(cases, steps=shortcut_steps, t_end=t_end, redistributed=True)
        for (inc, mu), v in zip(cases, red.values(), strict=True):
            v.update(inclination_deg=inc, wall_friction=mu)
            v.pop("runs", None)
        th["shortcut_redistributed"] = red
        _write(path, data)
        log(f"shortcut thresholds, wall torque / sqrt(1 + mu^2): {time.perf_counter() - t0:.0f} s")
    for inc in law_inclinations:
        for mu in law_frictions:
            key = case_key(float(inc), float(mu))
            if key in data["laws"]:
                continue
            t0 = time.perf_counter()
            lc = law_case(float(inc), float(mu), n=n_law, t_end=t_end)
            lc.update(
                inclination_deg=float(inc), wall_friction=float(mu), wall_s=time.perf_counter() - t0
            )
            if key not in data["soft_string"]:
                diag = soft_string_diagnostics(case_parameters(inc, mu, t_end=t_end))
                data["soft_string"][key] = {"inclination_deg": inc, "wall_friction": mu, **diag}
            data["laws"][key] = lc
            _write(path, data)
            log(f"law {key}: {lc['wall_s']:.0f} s")
    data["summary"] = _summarise(data)
    data["complete"] = True
    _write(path, data)
    return data
