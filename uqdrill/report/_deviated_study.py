"""The report's study of where 3-D matters in a deviated well: the Cosserat model against the
engineer's torsional shortcut (wall friction lumped from the soft string), read from the
committed ``data/deviated_study.json`` (`pipelines/deviated_study.py`); no simulation here."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["DEVIATED_STUDY", "DEVIATED_STUDY_CAPTIONS", "deviated_study_blocks"]

DEVIATED_STUDY = "deviated_study.json"
#: A net rate of the contact point about the hole above this counts as whirl (rev/s).
WHIRL_REV_PER_S = 0.05
DEVIATED_STUDY_CAPTIONS = {
    "deviated_thresholds.png": "Stick-slip threshold in a1 (sustained stick-slip below it) "
    "against the tangent inclination of the J well, one colour per wall friction: the Cosserat "
    "model (solid, with its final bisection bracket) and the torsional shortcut with the wall "
    "friction lumped from the soft string (dashed); dotted: the shortcut with its wall torques "
    "divided by sqrt(1 + mu²).",
    "deviated_threshold_difference.png": "The shortcut's threshold relative to the Cosserat "
    "model's, in percent, per inclination and wall friction; cells within ±5 % framed.",
    "deviated_laws.png": "Laws of the mean surface torque and the mean bit speed on the 20-100 s "
    "window under the paper's lognormal law of a1: median (marker) and 10-90 % range (bar) of "
    "both models, per inclination and wall friction.",
    "deviated_contact.png": "Why: the Cosserat model's mean wall contact force (steady rotation "
    "at the top of the threshold bracket) relative to the soft string's, with the rotating "
    "Cosserat string's 1/sqrt(1 + mu²) (dotted, the pipe climbing the wall), and the whirl "
    "rate of the contact point at the monitor depths.",
}


def _load(data_dir: Path) -> dict[str, Any] | None:
    path = Path(data_dir) / DEVIATED_STUDY
    if not path.exists():
        return None
    out: dict[str, Any] = json.loads(path.read_text())
    return out


def _pct(x: float) -> str:
    return f"{100.0 * x:+.1f} %"


def _cases_text(rows: Sequence[dict[str, Any]]) -> str:
    return ", ".join(
        f"{r['inclination_deg']:g}° / {r['wall_friction']:g} ({_pct(r['relative_difference'])})"
        for r in rows
    )


def _steady_contact(c: dict[str, Any]) -> dict[str, Any] | None:
    """The Cosserat run at the top of its threshold bracket (no sustained stick-slip)."""
    hi = c["bracket"][1]
    runs = [r for r in c["runs"] if r["a1"] == hi and not r["sustained"]]
    return runs[0] if runs else None


def _figures(data: dict[str, Any], out: Path) -> list[str]:
    import numpy as np

    from uqdrill._figures import COLORS, new_figure, ramp, save_figure

    setup = data["setup"]
    incs = setup["inclinations_deg"]
    mus = setup["frictions"]
    th_c, th_s = data["thresholds"]["cosserat"], data["thresholds"]["shortcut"]
    colours = ramp(len(mus), "viridis", (0.0, 0.8))
    figures = []

    def key(i: float, m: float) -> str:
        return f"inc{i:g}_mu{m:g}"

    # thresholds against inclination
    fig, ax = new_figure(figsize=(7.0, 4.2))
    for m, col in zip(mus, colours, strict=True):
        cs = [th_c.get(key(i, m), {}) for i in incs]
        ss = [th_s.get(key(i, m), {}) for i in incs]
        yc = np.array([np.nan if c.get("threshold") is None else 1e3 * c["threshold"] for c in cs])
        ys = np.array([np.nan if s.get("threshold") is None else 1e3 * s["threshold"] for s in ss])
        lo = np.array([1e3 * c["bracket"][0] if c else np.nan for c in cs])
        hi = np.array([1e3 * c["bracket"][1] if c else np.nan for c in cs])
        ax.errorbar(incs, yc, yerr=[yc - lo, hi - yc], color=col, marker="o", ms=4, capsize=2,
                    label=f"Cosserat, wall friction {m:g}")  # fmt: skip
        ax.plot(incs, ys, color=col, ls="--", marker="s", ms=3, mfc="none",
                label=f"shortcut, wall friction {m:g}")  # fmt: skip
        red = data["thresholds"].get("shortcut_redistributed", {})
        yr = [red.get(key(i, m), {}).get("threshold") for i in incs]
        if any(v is not None for v in yr):
            ax.plot(incs, [np.nan if v is None else 1e3 * v for v in yr], color=col, ls=":",
                    lw=1)  # fmt: skip
    ax.set_xlabel("tangent inclination [°]")
    ax.set_ylabel("stick-slip threshold a1 [mm/s]")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    save_figure(fig, out / "deviated_thresholds.png")
    figures.append("deviated_thresholds.png")

    # percent difference map
    diff = np.full((len(mus), len(incs)), np.nan)
    for a, m in enumerate(mus):
        for b, i in enumerate(incs):
            c, s = th_c.get(key(i, m)), th_s.get(key(i, m))
            if c and s and c.get("threshold") and s.get("threshold"):
                diff[a, b] = 100.0 * (s["threshold"] / c["threshold"] - 1.0)
    fig, ax = new_figure(figsize=(7.0, 3.4))
    lim = max(5.0, float(np.nanmax(np.abs(diff)))) if np.any(np.isfinite(diff)) else 5.0
    im = ax.imshow(diff, cmap="cividis", vmin=-lim, vmax=lim, aspect="auto", origin="lower")
    for a in range(len(mus)):
        for b in range(len(incs)):
            if np.isfinite(diff[a, b]):
                light = (diff[a, b] + lim) / (2 * lim) > 0.6
                ax.text(b, a, f"{diff[a, b]:+.1f}", ha="center", va="center", fontsize=8,
                        color=COLORS["black"] if light else "white")  # fmt: skip
                if abs(diff[a, b]) <= 100 * data["summary"]["agreement"]:
                    ax.add_patch(_frame(b, a))
    ax.set_xticks(range(len(incs)), [f"{i:g}" for i in incs])
    ax.set_yticks(range(len(mus)), [f"{m:g}" for m in mus])
    ax.set_xlabel("tangent inclination [°]")
    ax.set_ylabel("wall friction coefficient")
    bar = fig.colorbar(im, ax=ax)
    bar.set_label("shortcut vs Cosserat threshold [%]")
    save_figure(fig, out / "deviated_threshold_difference.png")
    figures.append("deviated_threshold_difference.png")

    # laws
    laws = data.get("laws", {})
    if laws:
        lincs = setup["law_inclinations_deg"]
        lmus = setup["law_frictions"]
        lcol = ramp(len(lmus), "viridis", (0.0, 0.8))
        fig, axes = new_figure(1, 2, figsize=(9.0, 3.8))
        axes = axes.ravel()
        quantities = (
            ("mean_top_torque", 1e-3, "mean surface torque [kN·m]"),
            ("mean_bit_speed_rpm", 1.0, "mean bit speed [rpm]"),
        )
        for ax, (name, scale, label) in zip(axes, quantities, strict=True):
            for k, (m, col) in enumerate(zip(lmus, lcol, strict=True)):
                for model, shift, marker, fill in (
                    ("cosserat", -1.2, "o", col),
                    ("shortcut", 1.2, "s", "none"),
                ):
                    xs, med, q10, q90 = [], [], [], []
                    for i in lincs:
                        lc = laws.get(key(i, m))
                        if not lc:
                            continue
                        st = lc[f"{model}_{name}"]
                        xs.append(i + shift + 0.6 * (k - 1))
                        med.append(scale * st["q50"]["value"])
                        q10.append(scale * st["q10"]["value"])
                        q90.append(scale * st["q90"]["value"])
                    if not xs:
                        continue
                    y = np.array(med)
                    ax.errorbar(xs, y, yerr=[y - np.array(q10), np.array(q90) - y], color=col,
                                marker=marker, mfc=fill, ls="none", capsize=2, ms=4,
                                label=f"{'Cosserat' if model == 'cosserat' else 'shortcut'}, "
                                f"wall friction {m:g}")  # fmt: skip
            ax.set_xlabel("tangent inclination [°]")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7)
        save_figure(fig, out / "deviated_laws.png")
        figures.append("deviated_laws.png")

    # contact redistribution and whirl
    soft = data.get("soft_string", {})
    fig, axes = new_figure(1, 2, figsize=(9.0, 3.6))
    axes = axes.ravel()
    for m, col in zip(mus, colours, strict=True):
        xs, ratio, whirl = [], [], []
        for i in incs:
            c = th_c.get(key(i, m))
            s = soft.get(key(i, m))
            run = _steady_contact(c) if c else None
            if run is None or not s or s["contact_force"] <= 0.0:
                continue
            xs.append(i)
            ratio.append(run["mean_wall_contact_force"] / s["contact_force"])
            whirl.append(max(abs(w) for w in run["whirl_rev_per_s"]))
        if xs:
            axes[0].plot(xs, ratio, color=col, marker="o", ms=4, label=f"wall friction {m:g}")
            axes[0].axhline(1.0 / math.sqrt(1.0 + m * m), color=col, ls=":", lw=1)
            axes[1].plot(xs, whirl, color=col, marker="o", ms=4, label=f"wall friction {m:g}")
    axes[0].set_xlabel("tangent inclination [°]")
    axes[0].set_ylabel("contact force ratio, Cosserat / soft string [-]")
    axes[1].set_xlabel("tangent inclination [°]")
    axes[1].set_ylabel("largest whirl rate [rev/s]")
    if axes[1].get_lines():
        axes[1].set_yscale("log")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    save_figure(fig, out / "deviated_contact.png")
    figures.append("deviated_contact.png")
    return figures


def _frame(x: float, y: float) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle((x - 0.5, y - 0.5), 1.0, 1.0, fill=False, lw=1.5, ec="#000000")


def _law_sentences(data: dict[str, Any], agreement: float) -> tuple[list[str], list[list[str]]]:
    rows = []
    torque_ok: list[str] = []
    torque_bad: list[str] = []
    sd_bad: list[str] = []
    median_diff: list[float] = []
    bad_mu: set[float] = set()
    for lc in data.get("laws", {}).values():
        tc, ts = lc["cosserat_mean_top_torque"], lc["shortcut_mean_top_torque"]
        bc, bs = lc["cosserat_mean_bit_speed_rpm"], lc["shortcut_mean_bit_speed_rpm"]
        d_t = ts["mean"]["value"] / tc["mean"]["value"] - 1.0
        d_sd = bs["sd"]["value"] - bc["sd"]["value"]
        median_diff.append(abs(bs["q50"]["value"] - bc["q50"]["value"]))
        name = f"{lc['inclination_deg']:g}° / {lc['wall_friction']:g}"
        (torque_ok if abs(d_t) <= agreement else torque_bad).append(f"{name} ({_pct(d_t)})")
        if abs(d_t) > agreement:
            bad_mu.add(float(lc["wall_friction"]))
        if abs(d_sd) > max(2.0 * math.hypot(bs["sd"]["error"], bc["sd"]["error"]), 0.5):
            sd_bad.append(f"{name} ({bs['sd']['value']:.2f} vs {bc['sd']['value']:.2f} rpm)")
        rows.append(
            [
                name,
                f"{1e-3 * tc['mean']['value']:.2f} ± {1e-3 * tc['mean']['error']:.2f}",
                f"{1e-3 * ts['mean']['value']:.2f} ± {1e-3 * ts['mean']['error']:.2f}",
                _pct(d_t),
                f"{bc['q50']['value']:.2f} [{bc['q10']['value']:.1f}, {bc['q90']['value']:.1f}]",
                f"{bs['q50']['value']:.2f} [{bs['q10']['value']:.1f}, {bs['q90']['value']:.1f}]",
                f"{bc['sd']['value']:.2f} / {bs['sd']['value']:.2f}",
            ]
        )
    text = []
    explained = _torque_explained(data)
    if rows:
        text.append(
            f"Mean surface torque under the a1 law: the shortcut's mean is within "
            f"{100 * agreement:g} % of the Cosserat model's in {len(torque_ok)} of {len(rows)} "
            f"cases ({', '.join(torque_ok) or 'none'})"
            + (f"; it is off by more in {', '.join(torque_bad)}" if torque_bad else "")
            + "."
        )
    if explained:
        gap = max(abs(e["actual"] - e["predicted"]) for e in explained)
        worst = max(explained, key=lambda e: abs(e["actual"]))
        text.append(
            "The torque difference is the contact redistribution: with W the shortcut's wall "
            "torque (mu r times the soft string's contact force) and c the Cosserat runs' own "
            "mean wall contact force over the soft string's, the shortcut's excess should be "
            "W (1 - c) / T, T the Cosserat model's mean torque. That predicts the measured "
            f"differences to {100 * gap:.2f} percentage points in every inclined case (at "
            f"{worst['name']}: c = {worst['c']:.3f}, the wall carrying "
            f"{100 * worst['share']:.0f} % of the torque, predicted "
            f"{_pct(worst['predicted'])}, measured {_pct(worst['actual'])}). "
            + (
                f"So the shortcut misses the {100 * agreement:g} % mark on the torque only at "
                f"wall friction {', '.join(f'{m:g}' for m in sorted(bad_mu))}, where the wall "
                "carries most of the torque and the soft string overstates the normal force by "
                "about sqrt(1 + mu²)."
                if bad_mu
                else f"So the shortcut holds the {100 * agreement:g} % mark on the torque in "
                "every case."
            )
        )
        k = max(range(len(median_diff)), key=lambda j: median_diff[j])
        text.append(
            "The mean bit speed's law: its median differs between the models by at most "
            f"{max(median_diff):.2f} rpm ({rows[k][0]}: {rows[k][4]} against {rows[k][5]} rpm, "
            "median [10 %, 90 %]); the mean over the 20-100 s window still holds the start-up, "
            "in which the top drive winds up the twist the surface torque needs, so the "
            "shortcut's larger wall torque shows there as a lower mean speed. Its spread (sd "
            "over the law) differs by more than two bootstrap errors and 0.5 rpm in "
            + (", ".join(sd_bad) if sd_bad else "no case")
            + "."
        )
    return text, rows


def _torque_explained(data: dict[str, Any]) -> list[dict[str, Any]]:
    """Per inclined law case: the measured relative torque difference and the one predicted
    from the Cosserat runs' contact force, ``W (1 - c) / T``."""
    out = []
    for key, lc in data.get("laws", {}).items():
        soft = data.get("soft_string", {}).get(key)
        if not soft or soft["contact_force"] <= 0.0:
            continue
        runs = [r for r in lc["cosserat"] if "failed" not in r]
        c = sum(r["mean_wall_contact_force"] for r in runs) / len(runs) / soft["contact_force"]
        t_c = lc["cosserat_mean_top_torque"]["mean"]["value"]
        t_s = lc["shortcut_mean_top_torque"]["mean"]["value"]
        w = soft["wall_torque"]
        out.append(
            {
                "name": f"{lc['inclination_deg']:g}° / {lc['wall_friction']:g}",
                "c": c,
                "share": w / t_s,
                "actual": t_s / t_c - 1.0,
                "predicted": w * (1.0 - c) / t_c,
            }
        )
    return out


def deviated_study_blocks(
    data_dir: str | Path, out: str | Path
) -> tuple[list[tuple[Any, ...]], list[str]]:
    """Report blocks of the study and the figures drawn into ``out`` (from the committed JSON
    in ``data_dir``). Blocks: ``("h2" | "p", text)``, ``("figure", file, caption)``,
    ``("table", header, rows)``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    blocks: list[tuple[Any, ...]] = [
        ("h2", "Where 3-D matters: the Cosserat model against the torsional shortcut")
    ]
    data = _load(Path(data_dir))
    if data is None or "summary" not in data:
        blocks.append(("p", f"Left out: no complete {DEVIATED_STUDY} in {data_dir}."))
        return blocks, []
    summary = data["summary"]
    agreement = float(summary["agreement"])
    rows = summary["thresholds"]
    within = [r for r in rows if abs(r["relative_difference"]) <= agreement]
    outside = [r for r in rows if abs(r["relative_difference"]) > agreement]
    setup = data["setup"]
    blocks.append(
        (
            "p",
            "The engineer's shortcut for a deviated well is a torsional model with the wall "
            "friction lumped as a distributed torque mu N(s) r: the soft string's contact force "
            "N(s) (on bottom at the WOB) times the pipe's radius, regularised as the core's "
            "friction; the same string sections, top-drive PI controller, Tucker-Wang law at "
            "F = WOB and bit inertia as the Cosserat model (`uqdrill.studies._torsional`). "
            "In the vertical paper case the two agree to 0.3 rpm over a whole 100-s run "
            "(`tests/studies/test_torsional_shortcut.py`). Here "
            "both run the paper's string at 100 kN and 100 rpm in a 3 000 m J well (kickoff "
            "500 m, build 3°/30 m) over tangent inclinations "
            f"{', '.join(f'{i:g}' for i in setup['inclinations_deg'])}° and wall frictions "
            f"{', '.join(f'{m:g}' for m in setup['frictions'])} "
            f"(`pipelines/deviated_study.py`, `data/{DEVIATED_STUDY}`).",
        )
    )
    vertical = [r for r in rows if r["inclination_deg"] == 0.0]
    text = (
        f"Stick-slip threshold in a1 (100-s runs, bisection): the shortcut is within "
        f"{100 * agreement:g} % of the Cosserat model in {len(within)} of {len(rows)} cases"
    )
    if outside:
        text += f"; it misses by more in {_cases_text(outside)}"
    if vertical:
        worst = max(abs(r["relative_difference"]) for r in vertical)
        text += (
            f". In the vertical row (0°, no wall contact) the two thresholds differ by at most "
            f"{100 * worst:.2f} % (Cosserat brackets ±"
            f"{100 * max(r['cosserat_bracket_rtol'] for r in vertical):.2f} %)"
        )
    blocks.append(("p", text + "."))
    if rows:
        cos = [r["cosserat"] for r in rows]
        sho = [r["shortcut"] for r in rows]
        spread = (
            f"Over the whole grid the Cosserat thresholds lie in {1e3 * min(cos):.3f}–"
            f"{1e3 * max(cos):.3f} mm/s and the shortcut's in {1e3 * min(sho):.3f}–"
            f"{1e3 * max(sho):.3f} mm/s: neither inclination nor wall friction moves the "
            f"threshold by more than {100 * (max(cos) / min(cos) - 1):.1f} %"
        )
        red = [r for r in rows if "redistributed" in r]
        if red:
            shift = max(abs(r["redistributed"] / r["shortcut"] - 1.0) for r in red)
            red_in = [r for r in red if abs(r["redistributed_relative_difference"]) <= agreement]
            spread += (
                ", and dividing the shortcut's wall torques by sqrt(1 + mu²) (the share of the "
                "soft string's contact force a rotating Cosserat string puts into the normal "
                f"force) moves its thresholds by at most {100 * shift:.2f} % (within "
                f"{100 * agreement:g} % of the Cosserat model in {len(red_in)} of {len(red)} "
                "cases)"
            )
        spread += (
            ". That is what one expects: the wall friction is a Coulomb torque regularised "
            "below v_reg / r = 0.16 rad/s, and at 100 rpm its slope is (v_reg / r Omega)² = "
            "2e-4 of torque / speed, so it adds torque but next to no damping to the "
            "torsional oscillation that the bit law's falling torque drives, in the 3-D model "
            "as in the 1-D one; what sets the onset (the bit law, the bit's inertia, the "
            "string's torsion and the top drive) the shortcut has exactly."
        )
        blocks.append(("p", spread))
    blocks.append(("p", _why(data)))
    figures = _figures(data, out)
    for fig in figures[:2]:
        blocks.append(("figure", fig, DEVIATED_STUDY_CAPTIONS[fig]))
    blocks.append(
        (
            "table",
            [
                "inclination [°]",
                "wall friction",
                "Cosserat threshold [mm/s]",
                "bracket [mm/s]",
                "shortcut threshold [mm/s]",
                "difference",
            ],
            [
                [
                    f"{r['inclination_deg']:g}",
                    f"{r['wall_friction']:g}",
                    f"{1e3 * r['cosserat']:.3f}",
                    _bracket_text(data, r["case"]),
                    f"{1e3 * r['shortcut']:.3f}",
                    _pct(r["relative_difference"]),
                ]
                for r in rows
            ],
        )
    )
    law_text, law_rows = _law_sentences(data, agreement)
    for t in law_text:
        blocks.append(("p", t))
    if "deviated_laws.png" in figures:
        blocks.append(("figure", "deviated_laws.png", DEVIATED_STUDY_CAPTIONS["deviated_laws.png"]))
    if law_rows:
        blocks.append(
            (
                "table",
                [
                    "inclination / wall friction",
                    "Cosserat mean torque [kN·m]",
                    "shortcut mean torque [kN·m]",
                    "difference",
                    "Cosserat bit speed median [10 %, 90 %] [rpm]",
                    "shortcut bit speed median [10 %, 90 %] [rpm]",
                    "bit speed sd Cosserat / shortcut [rpm]",
                ],
                law_rows,
            )
        )
    if "deviated_contact.png" in figures:
        blocks.append(
            ("figure", "deviated_contact.png", DEVIATED_STUDY_CAPTIONS["deviated_contact.png"])
        )
    return blocks, figures


def _bracket_text(data: dict[str, Any], key: str) -> str:
    lo, hi = data["thresholds"]["cosserat"][key]["bracket"]
    return f"{1e3 * lo:.3f}–{1e3 * hi:.3f}"


def _why(data: dict[str, Any]) -> str:
    """The reasons, in numbers: contact redistribution, whirl, buckled sections."""
    th_c = data["thresholds"]["cosserat"]
    soft = data.get("soft_string", {})
    ratios, whirls, offsets = [], [], []
    for key, c in th_c.items():
        run = _steady_contact(c)
        s = soft.get(key)
        if run is None or not s:
            continue
        if s["contact_force"] > 0.0:
            mu = c["wall_friction"]
            ratios.append(
                (run["mean_wall_contact_force"] / s["contact_force"], mu, c["inclination_deg"])
            )
        whirls.append(max(abs(w) for w in run["whirl_rev_per_s"]))
        offsets.append(run["max_radial_offset"])
    buckled = [s["buckled_length_inclined"] for s in soft.values()]
    worst_ratio = max((s["max_compression_over_critical_inclined"] for s in soft.values()),
                      default=0.0)  # fmt: skip
    parts = ["Why."]
    if ratios:
        r = [x[0] for x in ratios]
        dev = [x[0] * math.sqrt(1.0 + x[1] ** 2) - 1.0 for x in ratios]
        parts.append(
            "Contact redistribution: rotating at the top of its threshold bracket, the Cosserat "
            f"string's wall contact force is {min(r):.3f}–{max(r):.3f} of the soft string's "
            "(the shortcut's N), and that ratio times sqrt(1 + mu²) is "
            f"{1 + min(dev):.3f}–{1 + max(dev):.3f}: the pipe climbs the wall until the normal "
            "force and the circumferential friction together carry the lateral load, so the "
            "soft string's N, and with it the shortcut's wall torque, is too large by about "
            "sqrt(1 + mu²) (2 % at mu = 0.2, 8 % at mu = 0.4), besides what the bending "
            "stiffness moves at the kickoff."
        )
    if whirls:
        rolls = max(whirls) >= WHIRL_REV_PER_S
        parts.append(
            f"Whirl: the contact point's net rate about the hole at the monitor depths is at "
            f"most {3600 * max(whirls):.2f} rev/h in those runs, and the largest radial offset "
            f"{1e3 * max(offsets):.1f} mm (clearance "
            f"{1e3 * data.get('clearance', 0.01):.0f} mm): "
            + (
                "the pipe rolls round the hole in some cases, which the shortcut cannot represent."
                if rolls
                else "the pipe stays where gravity puts it and does not roll round the hole "
                "(below "
                f"{WHIRL_REV_PER_S:g} rev/s), so whirl is not what separates the models."
            )
        )
    parts.append(
        "Buckled sections: the soft string's compression stays below Dawson and Paslay's "
        "sinusoidal buckling load in every inclined section "
        f"(at most {worst_ratio:.2f} of it; buckled inclined length "
        f"{max(buckled, default=0.0):.0f} m), so none of the differences comes from buckling."
        if max(buckled, default=0.0) == 0.0
        else "Buckled sections: the soft string's compression exceeds Dawson and Paslay's "
        f"sinusoidal buckling load over up to {max(buckled):.0f} m of inclined hole "
        f"(at most {worst_ratio:.2f} of it)."
    )
    return " ".join(parts)
