"""The rules every figure of uqdrill keeps, checked on matplotlib Figure objects, and a recorder
of the figures a piece of code saves.

`figure_problems(fig)` lists what a reader would have to hunt for: an axis without a label, a
dimensional quantity without its unit in brackets, an internal name in a title, label or legend
(``JointLaw(``, ``omega_target``, ``a1 = 0.003429``, snake_case identifiers, ``3.4e-3``-style
numbers), a colour map outside the colour-blind-safe set (`uqdrill._figures.COLORMAPS`), red and
green lines on one axes. `record_figures()` patches ``Figure.savefig`` so that every figure
saved inside it is kept (with the path it was written to) for those checks.
"""

from __future__ import annotations

import colorsys
import contextlib
import re
from collections.abc import Iterator
from pathlib import Path

from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

from uqdrill._figures import COLORMAPS

#: Words naming a quantity that has a unit: its label must give the unit in brackets.
DIMENSIONAL = re.compile(
    r"\b(speed|WOB|weight on bit|torque|a1|a5|time|duration|period|PDF|density|depth|"
    r"displacement|position|force|frequency|standard deviation)\b",
    re.IGNORECASE,
)
#: A unit in brackets (``[kN]``, ``[1/rpm]``) or "in <unit>" / ", <unit>" after the quantity.
HAS_UNIT = re.compile(r"\[[^\]]+\]")
#: Internal names a user never typed.
INTERNAL = [
    (re.compile(r"JointLaw\("), "a law's repr"),
    (re.compile(r"omega_target"), "an axis's internal name"),
    (re.compile(r"\ba[0-9]\s*=\s*0\.00"), "a parameter in SI without its unit"),
    (re.compile(r"\b[A-Za-z][A-Za-z0-9]*_[A-Za-z0-9_]+\b"), "a snake_case identifier"),
    (re.compile(r"\d(\.\d+)?e[-+]?\d"), "a number in e-notation (give it in a unit with prefix)"),
    (re.compile(r"\bx paper\b"), "x for times"),
]
#: Left out of the name checks: mathtext, and an option with the value a user types
#: (``--method pce_piecewise``).
_EXEMPT = re.compile(r"\$[^$]*\$|--[a-z][a-z-]*[ =]\S+")


def _texts(fig: Figure) -> list[tuple[str, str]]:
    """``(where, text)`` of every title, axis label, legend entry and annotation."""
    out: list[tuple[str, str]] = []
    if fig._suptitle is not None:  # noqa: SLF001 - matplotlib keeps it there
        out.append(("suptitle", fig._suptitle.get_text()))
    for legend in fig.legends:
        out += [("figure legend", t.get_text()) for t in legend.get_texts()]
    for ax in fig.axes:
        for where in ("left", "center", "right"):
            out.append(("title", ax.get_title(where)))
        out.append(("x label", ax.get_xlabel()))
        out.append(("y label", ax.get_ylabel()))
        legend = ax.get_legend()
        if legend is not None:
            out += [("legend", t.get_text()) for t in legend.get_texts()]
        out += [("text", t.get_text()) for t in ax.texts]
    return [(w, t) for w, t in out if t]


def _hue_family(colour: object) -> str | None:
    try:
        r, g, b = to_rgb(colour)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    h, lightness, s = colorsys.rgb_to_hls(r, g, b)
    if s < 0.5 or not 0.2 < lightness < 0.8:
        return None
    if h < 0.04 or h > 0.96:
        return "red"
    if 0.22 < h < 0.44:
        return "green"
    return None


def _is_colorbar(ax: object) -> bool:
    return getattr(ax, "_colorbar", None) is not None


def _shares_label(ax: object, which: str) -> bool:
    """True when a sibling sharing this axis carries the label (shared-axis panels)."""
    group = ax.get_shared_x_axes() if which == "x" else ax.get_shared_y_axes()  # type: ignore[attr-defined]
    for other in group.get_siblings(ax):
        if other is not ax and (other.get_xlabel() if which == "x" else other.get_ylabel()):
            return True
    return False


def _no_ticks(ax: object, which: str) -> bool:
    """True when the axis shows no values (``set_yticks([])``): there is nothing to label."""
    ticks = ax.get_xticks() if which == "x" else ax.get_yticks()  # type: ignore[attr-defined]
    return len(ticks) == 0


def figure_problems(fig: Figure) -> list[str]:
    """What breaks the house rules in ``fig`` (empty when none)."""
    problems: list[str] = []
    for k, ax in enumerate(fig.axes):
        if not ax.get_visible() or not ax.axison:
            continue
        if _is_colorbar(ax):
            label = ax.get_ylabel() or ax.get_xlabel()
            if not label:
                problems.append(f"axes {k}: a colour bar without a label")
            continue
        for which, label in (("x", ax.get_xlabel()), ("y", ax.get_ylabel())):
            if not label:
                if _shares_label(ax, which) or _no_ticks(ax, which):
                    continue
                problems.append(f"axes {k} ({ax.get_title()!r}): no {which} label")
        families = {_hue_family(line.get_color()) for line in ax.get_lines()}
        families |= {
            _hue_family(tuple(c))
            for coll in ax.collections
            if coll.get_array() is None
            for c in coll.get_edgecolor()[:1]
        }
        if {"red", "green"} <= families:
            problems.append(f"axes {k} ({ax.get_title()!r}): red and green lines together")
        for mappable in [*ax.collections, *ax.images]:
            cmap = mappable.get_cmap() if mappable.get_array() is not None else None
            if cmap is None or cmap.name in ("unnamed", "from_list"):
                continue
            if cmap.name not in COLORMAPS:
                problems.append(f"axes {k}: colour map {cmap.name!r} is not colour-blind safe")
    for where, text in _texts(fig):
        bare = _EXEMPT.sub("", text)
        if where.endswith("label") and DIMENSIONAL.search(bare) and not HAS_UNIT.search(text):
            if not re.search(r"\b(CDF|probability|share|P\()", bare):
                problems.append(f"{where} {text!r}: a quantity without its unit in brackets")
        for pattern, what in INTERNAL:
            if pattern.search(bare):
                problems.append(f"{where} {text!r}: {what}")
    return problems


@contextlib.contextmanager
def record_figures() -> Iterator[list[tuple[Path, Figure]]]:
    """Every figure saved inside the block, with the path it was saved to.

    A map's figure is drawn inside the block even when the user cache holds its PNG
    (`uqdrill.maps.plot_map` caches the bytes by content): what is checked is what is drawn."""
    import uqdrill.maps._plot as map_plot

    saved: list[tuple[Path, Figure]] = []
    original = Figure.savefig
    original_key = map_plot._figure_key

    def savefig(self: Figure, fname: object, *args: object, **kwargs: object) -> object:
        saved.append((Path(str(fname)), self))
        return original(self, fname, *args, **kwargs)

    Figure.savefig = savefig  # type: ignore[method-assign]
    map_plot._figure_key = lambda *args, **kwargs: None  # type: ignore[assignment]
    try:
        yield saved
    finally:
        Figure.savefig = original  # type: ignore[method-assign]
        map_plot._figure_key = original_key


def problems_of(saved: list[tuple[Path, Figure]]) -> dict[str, list[str]]:
    """``{file name: problems}`` of the figures that break a rule."""
    out = {}
    for path, fig in saved:
        found = figure_problems(fig)
        if found:
            out[path.name] = found
    return out
