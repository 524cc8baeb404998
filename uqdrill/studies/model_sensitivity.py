"""Which modelling choices move the stick-slip edge at the nominal a1?

The nominal case (paper parameters, a1 = 3.429e-3 m/s) is simulated directly once with the
defaults and once per variant: first the choices the paper leaves open and we documented
(mud damping, numerical dissipation, the force in the Tucker-Wang law, the top drive's axial
mode, the bit's lateral condition, the imperfection, the mesh), then the paper's own torsional
parameters (top-drive PI gain and inertia, regularisation speed of the law), then a string as
run (`uqdrill.params.field_string_parameters`: drill pipe over collars, two stabilisers); the
strings' bisected stick-slip thresholds come from ``data/field_string_threshold.json``
(``pipelines/field_string_threshold.py``). For each run: the
lowest bit speed after start-up and in the last 25 s, the SSI and the stick-slip flag. Writes
``model_sensitivity.png``, ``.csv`` and ``.json``. About ten 100-s simulations (15 s).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from uqdrill._figures import new_figure, save_figure
from uqdrill._io import write_csv, write_json
from uqdrill.params import field_string_parameters, paper_parameters
from uqdrill.simulation import simulate
from uqdrill.studies._common import DatabaseArg

#: name -> (group, section updates of the paper parameters)
VARIANTS: dict[str, tuple[str, dict[str, dict[str, Any]]]] = {
    "defaults": ("reference", {}),
    "no mud damping": ("open choice", {"damping": {"translational": 0.0}}),
    "no numerical dissipation (rho_inf = 1)": (
        "open choice",
        {"numerics": {"rho_inf": 1.0, "rho_inf_lateral": 1.0}},
    ),
    "F_bit = constant WOB": ("open choice", {"bit_torque": {"force_source": "wob"}}),
    "top drive on the hook load": ("open choice", {"top_drive": {"axial_mode": "hook_load"}}),
    "bit laterally free": ("open choice", {"bit": {"lateral": "free"}}),
    "no lateral imperfection": ("open choice", {"numerics": {"imperfection_amplitude": 0.0}}),
    "50 elements": ("open choice", {"string": {"n_elements": 50}}),
    "kp = 100 N m s/rad": ("paper parameter", {"top_drive": {"kp": 100.0}}),
    "kp = 400 N m s/rad": ("paper parameter", {"top_drive": {"kp": 400.0}}),
    "J_top = 5000 kg m^2": ("paper parameter", {"top_drive": {"rotary_inertia": 5000.0}}),
    "epsilon = 1 rad/s": ("paper parameter", {"bit_torque": {"epsilon": 1.0}}),
    # a string as run instead of the paper's uniform pipe (uqdrill.params.field_string_parameters)
    "field string (5-in pipe over 6.5-in collars)": ("string composition", {}),
}
#: Bisected stick-slip thresholds of the strings (pipelines/field_string_threshold.py).
THRESHOLDS_FILE = "field_string_threshold.json"
_SMALL = ("defaults", "no mud damping", "kp = 100 N m s/rad")
RPM = 30.0 / np.pi


def _thresholds() -> dict[str, Any]:
    """The committed bisection of each string's stick-slip threshold, or {} without it."""
    import json

    from uqdrill._data import data_dir

    path = Path(data_dir()) / THRESHOLDS_FILE
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    return {
        name: {"threshold_a1": v["threshold_a1"], "bracket": v["bracket"], "runs": len(v["runs"])}
        for name, v in data.items()
        if isinstance(v, dict)
    } | {"command": data.get("command", "")}


def main(out_dir: str | Path, db: DatabaseArg = None, *, small: bool = False) -> dict[str, Any]:
    """Run the variants at the nominal a1; return their bit-speed figures (rpm).

    ``db`` is accepted for the common study interface and not used: this study needs new
    simulations of variants that no sweep holds.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    base = paper_parameters()
    t_end = 40.0 if small else None
    names = _SMALL if small else tuple(VARIANTS)
    rows, runs = [], {}
    for name in names:
        group, updates = VARIANTS[name]
        params = (
            field_string_parameters().with_a1(base.bit_torque.a1)
            if group == "string composition"
            else base.replace(**updates)
        )
        res = simulate(params, t_end=t_end)
        w = res.rpm("bit_speed")
        t = res.t
        start = res.stick.window[0]
        late = t >= t[-1] - 25.0
        row: dict[str, Any] = {
            "variant": name,
            "group": group,
            "min_after_startup_rpm": float(w[t >= start].min()),
            "min_last_25s_rpm": float(w[late].min()),
            "max_after_startup_rpm": float(w[t >= start].max()),
            "ssi": float(res.stick.ssi),
            "stick_slip": bool(res.stick.stick_slip),
        }
        rows.append(row)
        runs[name] = (t, w)
    ref = rows[0]
    open_choices = [r for r in rows if r["group"] == "open choice"]
    spread_open = max(
        (abs(r["min_after_startup_rpm"] - ref["min_after_startup_rpm"]) for r in open_choices),
        default=0.0,
    )
    result = {
        "a1": float(base.bit_torque.a1),
        "stick_threshold_rpm": float(base.analysis.stick_threshold * RPM),
        "variants": rows,
        "largest_change_from_open_choices_rpm": float(spread_open),
        "stick_slip_variants": [r["variant"] for r in rows if r["stick_slip"]],
        "string_thresholds": _thresholds(),
        "figures": ["model_sensitivity.png"],
    }
    write_csv(out / "model_sensitivity.csv", list(rows[0]), [list(r.values()) for r in rows])
    write_json(result, out / "model_sensitivity.json")

    fig, grid = new_figure(1, 2, figsize=(12, 4.5))
    axes = grid[0]
    for name, (t, w) in runs.items():
        group = VARIANTS[name][0]
        style = {
            "reference": "-",
            "open choice": ":",
            "paper parameter": "--",
            "string composition": "-.",
        }[group]
        axes[0].plot(t, w, style, lw=1.0, label=name)
    axes[0].axhline(result["stick_threshold_rpm"], color="red", lw=0.7, ls=":")
    axes[0].set_xlabel("time t (s)")
    axes[0].set_ylabel("bit speed (rpm)")
    axes[0].set_title(f"nominal a1 = {base.bit_torque.a1:g} m/s", fontsize=9)
    axes[0].legend(fontsize=6, ncol=2)
    y = np.arange(len(rows))
    axes[1].barh(y, [r["min_after_startup_rpm"] for r in rows], color="0.6", label="after start-up")
    axes[1].barh(
        y, [r["min_last_25s_rpm"] for r in rows], height=0.4, color="C0", label="last 25 s"
    )
    axes[1].axvline(
        result["stick_threshold_rpm"], color="red", lw=0.7, ls=":", label="stick threshold"
    )
    axes[1].set_yticks(y, [r["variant"] for r in rows], fontsize=7)
    axes[1].invert_yaxis()
    axes[1].set_xlabel("lowest bit speed (rpm)")
    axes[1].legend(fontsize=7)
    save_figure(fig, out / "model_sensitivity.png")
    return result
