"""`stability_map`: the risk of stick-slip over a grid of operating points, with error bands.

For every cell of a design grid (default 60 x 60 over the two design axes of the database,
e.g. WOB x top-drive speed) the input law of the uncertain axes (e.g. the friction coefficient
``a1``) is integrated by a fixed quadrature: ``n_nodes`` equal-probability nodes for one
uncertain axis (the midpoints ``(k + 1/2) / K`` of its quantile function, truncated to the
database's box), a scrambled Sobol set mapped through the law for several. Every surrogate is
evaluated once on (coarse design grid) x (nodes) in one vectorised call, and its outputs are
interpolated by cubic splines along the design axes onto the requested grid (the surrogates
are smooth Gaussian-process means; the interpolated quantity is the classifier's *latent* mean,
so the regime boundary stays sharp).

Fields (arrays ``(n_x, n_y)``; ``x`` the first grid axis):

``p_sustained``
    P(sustained stick-slip): the law's mass where the classifier of sustained stick-slip says
    so. With one uncertain axis the latent mean is linear between nodes in probability, so the
    zero crossing is located between nodes instead of counted in steps of ``1/K``.
``p_stick``
    P(any stick phase after start-up), the same way.
``mean_ssi``
    E[SSI].
``low_bit_speed``
    The ``low_level`` (5 %) quantile of the pooled bit-speed law, rad/s: the speed the bit
    stays above 95 % of the time over the analysis window *and* the input law together. It is
    the quantile of the mixture ``F(s) = sum_k w_k F(s | node k)`` of the per-sample laws that
    the quantile surrogate (`uqdrill.uq._nd.QuantileSurrogate`, split by the sustained
    stick-slip regime and weighted by its probability) predicts at each node of the law, not
    the average of each sample's quantile (which overstates the speed wherever the regime is
    mixed).
``p_in_band``
    P(bit speed within +-``band`` (10 %) of the target): the expected time fraction.

Each field ``f`` has ``f + "_error"``, one standard error (`uqdrill.uq.ERROR_CONVENTION`, as
every ``+/-`` of the toolkit; the recommended window holds the field plus ``WINDOW_SIGMAS`` = 2
of them to the risk), combining in quadrature the surrogate error and the finite-node
(quadrature) error; a probability's error is at most 0.5 (the largest standard deviation of a
quantity in [0, 1]), and its band ``[f - e, f + e]`` is read clipped to [0, 1] (`band`):

- P(sustained stick-slip) and P(stick) at a cell are `uqdrill.uq._quadrature.regime_probability`
  of the database's own classifiers (`uqdrill.uq.fit_surrogate`), the code
  `uqdrill.uq.propagate` answers with at a point; the map evaluates it on a coarse grid of
  design points and interpolates the classifiers' latent means between them by cubic splines;
- surrogate error of a probability: the delete-d jackknife over the classifier's K-fold models
  (`uqdrill.uq._nd.RegimeClassifier.probability_error`, here per cell);
  of an expectation: the root-mean-square over the nodes of the GP predictive standard
  deviation (errors along the law's nodes taken as fully correlated: conservative);
- finite-node error: the difference between the K-node and the every-other-node quadrature;
- surrogate error of the pooled quantile: half the spread ``(Q(a + d) - Q(a - d)) / 2`` of the
  pooled law between the levels ``a +- d``, ``d`` the quantile surrogate's cross-validated
  Kolmogorov-Smirnov distance of one sample's law (a mixture errs less: conservative).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

import uqdrill._cache as _cache
from uqdrill._errors import UqdrillError
from uqdrill._io import OutputMixin, check_output_suffix, fmt, jsonable
from uqdrill._io import save as save_output
from uqdrill._limits import BYTES_PER_MAP_CELL_NODE, check_memory
from uqdrill._types import SweepReader
from uqdrill.maps._models import (
    classifier_proba,
    fit_map_models,
    models_identity,
    scalar_predict,
    target_speed,
)
from uqdrill.maps._safe import SafeEdge, largest_safe
from uqdrill.uq import JointLaw, fit_surrogate
from uqdrill.uq.surrogates import classifier_latents, half_nodes, law_nodes, regime_probability

__all__ = ["MAP_FIELDS", "MapError", "RecommendedWindow", "StabilityMap", "stability_map"]

MAP_FIELDS = ("p_sustained", "p_stick", "mean_ssi", "low_bit_speed", "p_in_band")
#: Fields computed only when asked for (`uqdrill.advise`: the objective and a limit).
EXTRA_FIELDS = ("mean_rop", "peak_top_torque")
FIELD_UNITS = {
    "p_sustained": "1",
    "p_stick": "1",
    "mean_ssi": "1",
    "low_bit_speed": "rad/s",
    "p_in_band": "1",
    "mean_rop": "m/s",
    "peak_top_torque": "N m",
}
FIELD_LABELS = {
    "p_sustained": "P(sustained stick-slip)",
    "p_stick": "P(any stick phase after start-up)",
    "mean_ssi": "E[SSI]",
    "low_bit_speed": "5 % quantile of the pooled bit-speed law",
    "p_in_band": "P(bit speed within 10 % of target)",
    "mean_rop": "E[rate of penetration]",
    "peak_top_torque": "E[99 % quantile of the top-drive torque]",
}
#: Default grid points per design axis.
GRID_N = 60
#: Design points per axis at which the surrogates are evaluated before interpolation.
COARSE_N = 20
#: The pooled bit-speed quantile is evaluated on a grid this many times coarser.
QUANTILE_COARSEN = 2
#: Default quadrature nodes of the input law.
N_NODES = 32
#: Standard errors added to a probability field by the recommended window (`StabilityMap.window`).
WINDOW_SIGMAS = 2.0
#: Largest standard error of a probability (the largest sd of a quantity in [0, 1]).
MAX_PROBABILITY_ERROR = 0.5
ERROR_METHOD = (
    "one standard error, sqrt(surrogate^2 + finite-node^2): surrogate = jackknife over the "
    "classifier's K-fold models (probabilities) or RMS of the GP predictive std over the law's "
    "nodes (expectations), half the pooled law's spread between levels a +- KS (CV Kolmogorov-"
    "Smirnov distance of the bit-speed law surrogate; the low quantile); finite-node = "
    "|K-node - every-other-node quadrature|"
)


class MapError(UqdrillError, ValueError):
    """A grid, law or option of `stability_map` is invalid (the message says what to change)."""


@dataclass(frozen=True)
class RecommendedWindow:
    """The largest axis-aligned rectangle of grid cells where the risk is at most ``risk``.

    Attributes
    ----------
    risk : float
    conservative : bool
        True: the upper edge of the band (risk + error) was held to ``risk``.
    x_range, y_range : (float, float)
        Extent in SI (grid values of its first and last cells), or None when no cell is safe.
    n_cells : int
    fraction : float
        Its share of the map's cells.
    """

    risk: float
    conservative: bool
    x_range: tuple[float, float] | None
    y_range: tuple[float, float] | None
    n_cells: int
    fraction: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "risk": self.risk,
            "conservative": self.conservative,
            "x_range": None if self.x_range is None else list(self.x_range),
            "y_range": None if self.y_range is None else list(self.y_range),
            "n_cells": self.n_cells,
            "fraction": self.fraction,
        }


@dataclass
class StabilityMap(OutputMixin):
    """A stochastic stability map (see the module docstring for the fields and their bands).

    Attributes
    ----------
    x_axis, y_axis : str
        Names of the grid's axes (``x`` the first index of every field).
    x, y : ndarray
        Grid values, SI.
    x_units, y_units : str
    fields : dict of str -> ndarray, shape (n_x, n_y)
        The fields and their ``*_error`` bands.
    nominal_latent : ndarray, shape (n_x, n_y)
        Latent mean of the sustained stick-slip classifier at the nominal point of the law
        (each uncertain axis at its law's mean, or ``nominal``): positive where the
        deterministic model at nominal friction predicts sustained stick-slip; its zero
        contour is the classic stability map's boundary. When the database holds a designed
        slice at that point (`uqdrill.uq._samples.find_slice`: samples sharing their
        uncertain coordinates, within ``SLICE_RTOL``), the latent of its own classifier over
        the design axes (``info["deterministic_boundary_from"]`` says which).
    nominal : dict of str -> float
    design_point : dict of str -> float
        Values of the other axes.
    info : dict
        ``n_nodes``, ``mass_outside``, ``error_method``, ``law``, surrogate CV figures.

    ``to_pandas()`` (one row per grid point) and ``to_xarray()`` (the fields over the two
    axes) carry the units; ``save(path)`` writes one ``.nc``, ``.csv`` or ``.json`` file by
    the suffix, or a folder of them when ``path`` has none.
    """

    OUTPUT_KIND: ClassVar[str] = "map"

    x_axis: str
    y_axis: str
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    x_units: str
    y_units: str
    fields: dict[str, NDArray[np.float64]]
    nominal_latent: NDArray[np.float64]
    nominal: dict[str, float]
    design_point: dict[str, float]
    info: dict[str, Any] = field(default_factory=dict)
    _boundary_fn: Any = field(default=None, repr=False)
    #: Digest of everything the map was computed from (`stability_map`'s result cache key),
    #: None for a database without content identity: the key of its figures' cache entries.
    _content_key: str | None = field(default=None, repr=False, compare=False)

    def __getattr__(self, name: str) -> Any:
        fields = self.__dict__.get("fields", {})
        if name in fields:
            return fields[name]
        raise AttributeError(f"{type(self).__name__!r} has no attribute {name!r}")

    @property
    def grid(self) -> dict[str, NDArray[np.float64]]:
        return {self.x_axis: self.x, self.y_axis: self.y}

    def window(
        self, risk: float = 0.05, *, conservative: bool = True, field: str = "p_sustained"
    ) -> RecommendedWindow:
        """The recommended window: the largest rectangle of cells where ``field`` (plus
        `WINDOW_SIGMAS` standard errors when ``conservative``) is at most ``risk``."""
        if not (isinstance(risk, int | float) and 0.0 <= risk <= 1.0):
            raise MapError(f"risk must be a probability in [0, 1], got {risk!r}")
        if field not in self.fields or not field.startswith("p_"):
            raise MapError(f"field must be a probability field of the map, got {field!r}")
        margin = WINDOW_SIGMAS * self.fields[field + "_error"] if conservative else 0.0
        value = self.fields[field] + margin
        mask = value <= risk
        (i0, i1, j0, j1), n = largest_rectangle(mask)
        if n == 0:
            return RecommendedWindow(float(risk), conservative, None, None, 0, 0.0)
        return RecommendedWindow(
            float(risk),
            conservative,
            (float(self.x[i0]), float(self.x[i1])),
            (float(self.y[j0]), float(self.y[j1])),
            int(n),
            float(n / mask.size),
        )

    def largest_safe_wob(
        self, risk: float = 0.05, *, include_band: bool = True, field: str = "p_sustained"
    ) -> SafeEdge:
        """The largest safe WOB at each value of the other grid axis (the top-drive speed):
        where ``field`` (plus `WINDOW_SIGMAS` standard errors with ``include_band``, the rule
        of `window`) first reaches ``risk`` going up from the grid's lowest WOB, with the
        crossing's standard error and the grid points bracketing it (`uqdrill.maps.SafeEdge`:
        ``rows()``, ``to_csv(path)``)."""
        if not (isinstance(risk, int | float) and 0.0 <= risk <= 1.0):
            raise MapError(f"risk must be a probability in [0, 1], got {risk!r}")
        if field not in self.fields or not field.startswith("p_"):
            raise MapError(f"field must be a probability field of the map, got {field!r}")
        if "wob" not in (self.x_axis, self.y_axis):
            raise MapError(f"the map's axes are {self.x_axis} and {self.y_axis}, not the WOB")
        first = self.x_axis == "wob"
        x, y = (self.x, self.y) if first else (self.y, self.x)
        sigmas = WINDOW_SIGMAS if include_band else 0.0
        cols = largest_safe(
            x,
            y,
            self.fields[field],
            self.fields[field + "_error"],
            float(risk),
            sigmas,
            along_first=not first,
        )
        return SafeEdge(
            "wob",
            self.y_axis if first else self.x_axis,
            self.x_units if first else self.y_units,
            self.y_units if first else self.x_units,
            float(risk),
            sigmas,
            y,
            *cols,
        )

    def band(self, field: str = "p_sustained") -> tuple[NDArray, NDArray]:
        """``(lower, upper)`` of the one-standard-error band of ``field``, a probability's
        clipped to [0, 1]."""
        value, err = self.fields[field], self.fields[field + "_error"]
        lo, hi = value - err, value + err
        if FIELD_UNITS.get(field) == "1" and field.startswith("p_"):
            lo, hi = np.clip(lo, 0.0, 1.0), np.clip(hi, 0.0, 1.0)
        return lo, hi

    def deterministic_boundary_at(self, axis: str, value: float, n: int = 801) -> float | None:
        """The other grid axis's value where the deterministic boundary (nominal law) crosses
        the line ``axis = value``: the first zero of the latent mean along it, located on
        ``n`` points (linear between them); None when the line does not cross it."""
        if axis not in (self.x_axis, self.y_axis):
            raise MapError(f"axis must be {self.x_axis!r} or {self.y_axis!r}, got {axis!r}")
        if self._boundary_fn is None:
            raise MapError("this map was read from a file: the boundary function is not kept")
        other = self.y if axis == self.x_axis else self.x
        line = np.linspace(other[0], other[-1], n)
        mu = self._boundary_fn(axis, float(value), line)
        return _first_crossing(line, mu)

    def to_dict(self, risk: float = 0.05) -> dict[str, Any]:
        """JSON-ready summary: axes, extrema of each field, the window, info."""
        return {
            "x_axis": self.x_axis,
            "y_axis": self.y_axis,
            "x": [float(self.x[0]), float(self.x[-1]), int(self.x.size)],
            "y": [float(self.y[0]), float(self.y[-1]), int(self.y.size)],
            "units": {self.x_axis: self.x_units, self.y_axis: self.y_units},
            "nominal": self.nominal,
            "design_point": self.design_point,
            "fields": {
                k: {"min": float(np.nanmin(v)), "max": float(np.nanmax(v)), "unit": FIELD_UNITS[k]}
                for k, v in self.fields.items()
                if k in FIELD_UNITS
            },
            "max_band": {
                k: float(np.nanmax(self.fields[k + "_error"]))
                for k in self.fields
                if k in FIELD_UNITS
            },
            "window": self.window(risk).to_dict(),
            "info": self.info,
        }

    def _variables(self) -> dict[str, tuple[NDArray[np.float64], str, str]]:
        """name -> (values (n_x, n_y), unit, long name) of every field and its band."""
        out = {}
        for name, values in self.fields.items():
            base = name.removesuffix("_error")
            label = FIELD_LABELS.get(base, base.replace("_", " "))
            if name != base:
                label = f"standard error of {label}"
            out[name] = (np.asarray(values, float), FIELD_UNITS.get(base, "1"), label)
        out["nominal_latent"] = (
            np.asarray(self.nominal_latent, float),
            "1",
            "latent mean of the sustained stick-slip classifier at the nominal law (> 0: "
            "sustained stick-slip; its zero contour is the deterministic boundary)",
        )
        return out

    def to_xarray(self) -> Any:
        """The fields, their ``*_error`` bands (one standard error) and ``nominal_latent``
        over the dimensions ``x_axis``, ``y_axis`` (coordinates in SI, ``units`` and
        ``long_name`` on every variable); attributes ``design_point``, ``nominal`` and the
        map's plain ``info`` entries."""
        import xarray as xr

        dims = (self.x_axis, self.y_axis)
        data = {
            k: (dims, v, {"units": u, "long_name": label})
            for k, (v, u, label) in self._variables().items()
        }
        coords = {
            self.x_axis: (self.x_axis, self.x, {"units": self.x_units, "long_name": self.x_axis}),
            self.y_axis: (self.y_axis, self.y, {"units": self.y_units, "long_name": self.y_axis}),
        }
        attrs = {f"info_{k}": v for k, v in jsonable(self.info).items()}
        attrs.update(design_point=self.design_point, nominal=self.nominal)
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_pandas(self) -> Any:
        """One row per grid point: the two axes (SI), every field and band, and
        ``nominal_latent``; units in ``attrs["units"]``."""
        import pandas as pd

        gx, gy = np.meshgrid(self.x, self.y, indexing="ij")
        variables = self._variables()
        table = pd.DataFrame(
            {
                self.x_axis: gx.ravel(),
                self.y_axis: gy.ravel(),
                **{k: v.ravel() for k, (v, _, _) in variables.items()},
            }
        )
        table.attrs["units"] = {
            self.x_axis: self.x_units,
            self.y_axis: self.y_units,
            **{k: u for k, (_, u, _) in variables.items()},
        }
        return table

    def _html_rows(self) -> tuple[str, list[tuple[str, str]]]:
        rows = [
            (f"{a} [{u}]", f"{v[0]:.4g} to {v[-1]:.4g}, {v.size} points")
            for a, u, v in (
                (self.x_axis, self.x_units, self.x),
                (self.y_axis, self.y_units, self.y),
            )
        ]
        if "law" in self.info:
            rows.append(("input law", str(self.info["law"])))
        if self.design_point:
            fixed = ", ".join(f"{k} = {v:.4g}" for k, v in self.design_point.items())
            rows.append(("fixed", fixed))
        for name, values in self.fields.items():
            if name not in FIELD_UNITS:
                continue
            lo, hi = float(np.nanmin(values)), float(np.nanmax(values))
            text = f"{fmt(lo)} to {fmt(hi, None, FIELD_UNITS[name])}"
            if name + "_error" in self.fields:
                text += f" (standard error at most {np.nanmax(self.fields[name + '_error']):.2g})"
            rows.append((FIELD_LABELS.get(name, name), text))
        if "p_sustained_error" in self.fields:
            win = self.window(0.05)
            text = "none"
            if win.x_range is not None and win.y_range is not None:
                text = (
                    f"{self.x_axis} {win.x_range[0]:.4g} to {win.x_range[1]:.4g}, {self.y_axis} "
                    f"{win.y_range[0]:.4g} to {win.y_range[1]:.4g} ({100 * win.fraction:.1f} % "
                    "of the map)"
                )
            rows.append(("window where P(sustained) + 2 errors <= 0.05", text))
        for key, what in (("n_samples", "sweep samples"), ("n_nodes", "nodes of the input law")):
            if key in self.info:
                rows.append((what, str(self.info[key])))
        return f"Stability map over {self.x_axis} x {self.y_axis} (SI units)", rows

    def _save_netcdf(self, path: Path) -> Path:
        """``map.nc`` (`to_xarray`); of a map with a content key, the file's bytes are kept
        in the cache (`uqdrill._cache.produced`): xarray is not imported again for it."""
        if self._content_key is None or not _cache.enabled():
            return save_output(self, path)

        def make() -> bytes:
            save_output(self, path)
            return path.read_bytes()

        key = {
            "map": self._content_key,
            "code": _cache.source_digest("uqdrill._io", "uqdrill.maps._map"),
        }
        data = _cache.produced("map-netcdf", key, make, fmt=MAP_OUTPUT_FORMAT)
        if not path.exists() or path.read_bytes() != data:
            path.write_bytes(data)
        return path

    def save(  # type: ignore[override]
        self, folder: str | Path, risk: float = 0.05, *, raw: bool = False
    ) -> dict[str, Path]:
        """Write the map; the files written, by suffix (``"nc"``, ``"npz"``, ...).

        A path with a suffix: that one file, in the format the suffix names (``.nc``,
        ``.csv``, ``.json``; any other is refused with `uqdrill._io.OutputFormatError`). A
        path without one: a folder of ``map.npz`` (grid, fields, bands, nominal latent),
        ``map.nc`` (`to_xarray`) and ``map.json`` (`to_dict` at ``risk``).
        """
        if raw:
            save_output(self, folder, raw=True)  # refused: a map has no raw draws
        path = Path(folder)
        if path.suffix:
            check_output_suffix(path, self.OUTPUT_KIND)
            if path.suffix.lower() == ".json":
                path.write_text(json.dumps(jsonable(self.to_dict(risk)), indent=1))
                return {"json": path}
            return {path.suffix.lower()[1:]: save_output(self, path)}
        folder = path
        folder.mkdir(parents=True, exist_ok=True)
        npz = folder / "map.npz"
        arrays: dict[str, Any] = {self.x_axis: self.x, self.y_axis: self.y}
        arrays["nominal_latent"] = self.nominal_latent
        arrays.update(self.fields)
        np.savez_compressed(npz, **arrays)
        nc = self._save_netcdf(folder / "map.nc")
        js = folder / "map.json"
        js.write_text(json.dumps(self.to_dict(risk), indent=1))
        return {"npz": npz, "nc": nc, "json": js}


def largest_rectangle(mask: NDArray[np.bool_]) -> tuple[tuple[int, int, int, int], int]:
    """Largest all-True axis-aligned rectangle of a 2-D mask: ``((i0, i1, j0, j1), cells)``
    with inclusive bounds (histogram-stack algorithm, ``O(n_x n_y)``)."""
    mask = np.asarray(mask, dtype=bool)
    nx, ny = mask.shape
    heights = np.zeros(ny, dtype=int)
    best, box = 0, (0, -1, 0, -1)
    for i in range(nx):
        heights = np.where(mask[i], heights + 1, 0)
        stack: list[int] = []
        for j in range(ny + 1):
            h = heights[j] if j < ny else 0
            while stack and heights[stack[-1]] >= h:
                top = stack.pop()
                left = stack[-1] + 1 if stack else 0
                area = int(heights[top]) * (j - left)
                if area > best:
                    best = area
                    box = (i - int(heights[top]) + 1, i, left, j - 1)
            stack.append(j)
    return box, best


def _first_crossing(x: NDArray, mu: NDArray) -> float | None:
    s = mu > 0
    idx = np.flatnonzero(s[1:] != s[:-1])
    if idx.size == 0:
        return None
    k = int(idx[0])
    a, b = mu[k], mu[k + 1]
    return float(x[k] + (x[k + 1] - x[k]) * a / (a - b))


# ------------------------------------------------------------------ inputs


def _as_law(law: Any, space: Any) -> JointLaw:
    if isinstance(law, JointLaw):
        return law
    if isinstance(law, Mapping):
        try:
            return JointLaw(law)
        except (TypeError, ValueError) as exc:
            raise MapError(f"law: {exc}") from None
    unc = space.uncertain
    if hasattr(law, "cdf") and len(unc) == 1:
        try:
            return JointLaw({unc[0]: law})
        except (TypeError, ValueError) as exc:
            raise MapError(f"law: {exc}") from None
    raise MapError(
        f"law must be a JointLaw, a mapping axis name -> law, or (for a database with one "
        f"uncertain axis) a univariate chaospy/scipy.stats law; got {type(law).__name__}"
    )


def _grid_values(space: Any, name: str, spec: Any) -> NDArray[np.float64]:
    axis = space.axis(name)
    if isinstance(spec, bool):
        raise MapError(f"grid[{name!r}] must be a count, (lo, hi, n) or values, got {spec!r}")
    if isinstance(spec, int | np.integer):
        if spec < 2:
            raise MapError(f"grid[{name!r}]={spec!r}: a grid axis needs at least 2 points")
        spec = (axis.lo, axis.hi, int(spec))
    if (
        isinstance(spec, tuple)
        and len(spec) == 3
        and isinstance(spec[2], int | np.integer)
        and not isinstance(spec[2], bool)
    ):
        lo, hi, n = spec
        if n < 2:
            raise MapError(f"grid[{name!r}]: n={n!r} must be at least 2")
        values = np.linspace(float(lo), float(hi), int(n))
    else:
        try:
            values = np.asarray(spec, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise MapError(
                f"grid[{name!r}] must be a count, (lo, hi, n) or an array of values, got {spec!r}"
            ) from None
    if values.size < 1 or not np.all(np.isfinite(values)):
        raise MapError(f"grid[{name!r}] must hold finite values, got {values!r}")
    if values.size > 1 and not np.all(np.diff(values) > 0):
        raise MapError(f"grid[{name!r}] must be strictly increasing")
    tol = 1e-9 * (axis.hi - axis.lo)
    if values[0] < axis.lo - tol or values[-1] > axis.hi + tol:
        raise MapError(
            f"grid[{name!r}] spans [{values[0]:g}, {values[-1]:g}] {axis.units} but the database "
            f"covers [{axis.lo:g}, {axis.hi:g}]: a map is not extrapolated; narrow the grid or "
            "extend the sweep"
        )
    return np.clip(values, axis.lo, axis.hi)


def _grid_count(spec: Any) -> int:
    """Points of one grid axis's specification, without building it (1 if unreadable: the
    specification is then refused by `_grid_values`)."""
    if isinstance(spec, int | np.integer) and not isinstance(spec, bool):
        return max(int(spec), 1)
    if isinstance(spec, tuple) and len(spec) == 3 and isinstance(spec[2], int | np.integer):
        return max(int(spec[2]), 1)
    return max(int(np.size(spec)), 1) if not isinstance(spec, str | bytes) else 1


def _check_map_memory(grid: Any, n_nodes: int) -> None:
    """Refuse a grid x nodes whose fields would not fit the memory budget, before building
    anything (`uqdrill._limits.BYTES_PER_MAP_CELL_NODE` per cell and node)."""
    counts = [GRID_N, GRID_N]
    if isinstance(grid, Mapping) and len(grid) == 2:
        counts = [_grid_count(spec) for spec in grid.values()]
    cells = float(counts[0]) * float(counts[1])
    check_memory(
        f"a map of {counts[0]} x {counts[1]} grid points and {n_nodes} law nodes",
        cells * n_nodes * BYTES_PER_MAP_CELL_NODE,
        "give fewer grid points (e.g. --wob 60kN:140kN:60 --rpm 60rpm:160rpm:60) or fewer --nodes",
    )


def _resolve(
    space: Any,
    law: JointLaw,
    grid: Any,
    design_point: Mapping[str, float] | None,
) -> tuple[list[str], list[NDArray], dict[str, float]]:
    for name in law.names:
        if name not in space.names:
            raise MapError(
                f"the law's parameter {name!r} is not an axis of the database "
                f"(axes: {', '.join(space.names)})"
            )
        if space.axis(name).role == "design":
            raise MapError(
                f"{name!r} is a design axis: a map is drawn over design axes, not integrated "
                "over them; put it on the grid or in design_point"
            )
    if grid is None:
        design = list(space.design)
        if len(design) != 2:
            raise MapError(
                f"the database has {len(design)} design axes ({', '.join(design) or 'none'}); "
                "give grid={axis: n or values, ...} with exactly two axes"
            )
        grid = {n: GRID_N for n in design}
    if not isinstance(grid, Mapping) or len(grid) != 2:
        raise MapError(
            "grid must be a mapping of exactly two axis names to a count, (lo, hi, n) or "
            f"values, e.g. {{'wob': 60, 'omega_target': 60}}; got {grid!r}"
        )
    names = list(grid)
    for name in names:
        if name not in space.names:
            raise MapError(
                f"grid axis {name!r} is not an axis of the database "
                f"(axes: {', '.join(space.names)})"
            )
        if name in law.names:
            raise MapError(f"{name!r} is both on the grid and drawn from the law")
    values = [_grid_values(space, n, grid[n]) for n in names]
    fixed = {}
    for name, value in dict(design_point or {}).items():
        if name not in space.names:
            raise MapError(f"design_point: {name!r} is not an axis of the database")
        if name in names or name in law.names:
            raise MapError(f"design_point: {name!r} is already on the grid or in the law")
        axis = space.axis(name)
        if not (axis.lo <= float(value) <= axis.hi):
            raise MapError(
                f"design_point[{name!r}]={value!r} lies outside the database's "
                f"[{axis.lo:g}, {axis.hi:g}] {axis.units}"
            )
        fixed[name] = float(value)
    missing = [n for n in space.names if n not in names and n not in law.names and n not in fixed]
    if missing:
        raise MapError(
            f"axes {', '.join(missing)} are neither on the grid, in the law nor fixed: give "
            "them a value with design_point={...} or a law"
        )
    return names, values, fixed


def _nodes(
    space: Any, law: JointLaw, n_nodes: int, mass_tol: float, truncate: bool, seed: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None, float]:
    """``(nodes (K, n_law), weights (K,), levels (K,) or None, mass outside)``: the law's
    quadrature of `uqdrill.uq.propagate` (`uqdrill.uq._quadrature.law_nodes`)."""
    try:
        return law_nodes(space, law, n_nodes, mass_tol=mass_tol, truncate=truncate, seed=seed)
    except ValueError as exc:
        raise MapError(str(exc)) from None


def _box_text(names: Sequence[str], lo: NDArray, hi: NDArray) -> str:
    return ", ".join(f"{n} in [{a:g}, {b:g}]" for n, a, b in zip(names, lo, hi, strict=True))


def _spline_to(values: NDArray, coarse: list[NDArray], fine: list[NDArray], k: int = 3) -> NDArray:
    """Interpolate ``values`` ``(n_cx, n_cy, ...)`` from the coarse grid to the fine one
    (splines of degree ``k``)."""
    from scipy.interpolate import make_interp_spline

    out = values
    for ax in (0, 1):
        c, f = coarse[ax], fine[ax]
        if c.size == f.size and np.array_equal(c, f):
            continue
        out = make_interp_spline(c, out, k=min(k, c.size - 1), axis=ax)(f)
    return out


def _weighted_quantiles(values: NDArray, weights: NDArray, levels: Sequence[float]) -> NDArray:
    """Quantiles at ``levels`` of the discrete laws ``(..., N)`` of atoms ``values`` with
    ``weights`` (summing to 1 along the last axis), linear between the atoms' mid-masses
    (the rule that returns the exact quantiles of a law given by its quantiles at the levels
    ``(k + 1/2) / N``); ``(len(levels), ...)``."""
    order = np.argsort(values, axis=-1, kind="stable")
    v = np.take_along_axis(values, order, axis=-1)
    wt = np.take_along_axis(weights, order, axis=-1)
    mid = np.cumsum(wt, axis=-1) - 0.5 * wt
    flat_v = v.reshape(-1, v.shape[-1])
    flat_m = mid.reshape(-1, mid.shape[-1])
    out = np.empty((len(levels), flat_v.shape[0]))
    for i, (vi, mi) in enumerate(zip(flat_v, flat_m, strict=True)):
        out[:, i] = np.interp(levels, mi, vi)
    return out.reshape((len(levels), *v.shape[:-1]))


def _pooled_low_quantile(
    sur: Any, u: NDArray, scale: NDArray, shape: tuple[int, int, int], w: NDArray, level: float
) -> tuple[NDArray, NDArray]:
    """The ``level`` quantile of the pooled bit-speed law on the coarse grid and its error
    (one standard error: surrogate and finite-node parts in quadrature).

    ``u`` holds the (coarse cell x law node) points, ``shape = (n_cx, n_cy, K)``, ``scale``
    their target speeds. At each point the quantile surrogate predicts one quantile row per
    regime (relative to the target speed) with its probability; the pooled law of a cell is
    their mixture over regimes and nodes (node weights ``w``)."""
    rows, row_w = sur.predict(u)
    r = rows.shape[0] // u.shape[0]
    rows = rows * np.tile(scale, r)[:, None]
    m = rows.shape[1]
    nx, ny, k = shape
    rows = rows.reshape(r, nx, ny, k, m)
    wts = row_w.reshape(r, nx, ny, k)

    def pooled(sl: slice, node_w: NDArray, levels: list[float]) -> NDArray:
        v = np.moveaxis(rows[:, :, :, sl, :], 0, 2).reshape(nx, ny, -1)
        a = np.moveaxis(wts[:, :, :, sl] * node_w, 0, 2)[..., None] / m
        a = np.broadcast_to(a, (nx, ny, r, node_w.size, m)).reshape(nx, ny, -1)
        return _weighted_quantiles(v, a / a.sum(axis=-1, keepdims=True), levels)

    d = float(getattr(sur, "cv_ks_", float("nan")))
    d = 0.0 if not math.isfinite(d) else d
    lo_hi = [max(level - d, 0.0), min(level + d, 1.0)]
    full = pooled(slice(None), w, [level, *lo_hi])
    half_sl = slice(0, None, 2)
    half = pooled(half_sl, w[half_sl] / w[half_sl].sum(), [level])[0]
    q = full[0]
    sur_err = 0.5 * (full[2] - full[1])
    return q, np.hypot(sur_err, np.abs(q - half))


def _coarse(values: NDArray, n: int) -> NDArray:
    if values.size <= n:
        return values
    return np.linspace(values[0], values[-1], n)


# ------------------------------------------------------------------ the map


def stability_map(
    db: SweepReader,
    law: Any,
    qoi: str | Sequence[str] | None = None,
    *,
    grid: Mapping[str, Any] | None = None,
    design_point: Mapping[str, float] | None = None,
    nominal: Mapping[str, float] | None = None,
    n_nodes: int = N_NODES,
    coarse: int = COARSE_N,
    low_level: float = 0.05,
    band: float = 0.1,
    mass_tol: float = 1e-3,
    truncate: bool = False,
    hyperparameters: Any = True,
    random_state: int = 0,
) -> StabilityMap:
    """The stochastic stability map of an N-D sweep database under an input law.

    Parameters
    ----------
    db
        An N-D sweep database (`uqdrill.sweep.SweepDatabase`) with at least two axes to map
        over, e.g. ``a1`` (uncertain), ``wob`` and ``omega_target`` (design).
    law
        `uqdrill.uq.JointLaw` over uncertain axes (or a mapping name -> law, or one univariate
        law when the database has one uncertain axis).
    qoi
        Fields to compute (`MAP_FIELDS`), default all; ``"p_sustained"`` is always computed.
    grid
        ``{axis: n | (lo, hi, n) | values}`` for exactly two axes not in the law; default
        60 x 60 over the database's two design axes, on their bounds.
    design_point
        Values (SI) of any other axis.
    nominal
        The uncertain axes' values of the deterministic boundary; default the law's means.
    n_nodes
        Quadrature nodes of the law (>= 4).
    coarse
        Design points per axis where the surrogates are evaluated before cubic-spline
        interpolation onto the grid (>= 4; a grid axis with fewer points is evaluated as is).
    low_level, band
        Level of the low bit-speed quantile; relative half-width of the band about the target.
    mass_tol, truncate
        The law's probability outside the database's box above which it is refused, unless
        ``truncate`` conditions it on the box (reported as ``info["mass_outside"]``).
    hyperparameters
        Where the surrogates' fitted kernels are kept (`uqdrill.maps.fit_map_models`).
    random_state
        Seed of the surrogates (and of the Sobol nodes of a multivariate law).

    Returns
    -------
    StabilityMap

    Examples
    --------
    >>> import uqdrill                                          # doctest: +SKIP
    >>> m = uqdrill.stability_map(db, {"a1": law})              # doctest: +SKIP
    >>> m.window(0.05).x_range                                  # doctest: +SKIP
    """
    space = getattr(db, "space", None)
    if space is None:
        raise MapError("db must be a sweep database (uqdrill.sweep.SweepDatabase) with a space")
    for name, value, least in (("n_nodes", n_nodes, 4), ("coarse", coarse, 4)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
            raise MapError(f"{name} must be an integer >= {least}, got {value!r}")
    if not (0.0 < low_level < 1.0):
        raise MapError(f"low_level must lie in (0, 1), got {low_level!r}")
    if not (0.0 < band < 1.0):
        raise MapError(f"band must lie in (0, 1), got {band!r}")
    _check_map_memory(grid, int(n_nodes))
    wanted = _fields(qoi)
    law = _as_law(law, space)
    names, fine, fixed = _resolve(space, law, grid, design_point)
    nodes, w, levels, outside = _nodes(space, law, int(n_nodes), mass_tol, truncate, random_state)
    nominal_point = _nominal(space, law, nominal)
    settings = {
        "coarse": int(coarse),
        "low_level": low_level,
        "band": band,
        "mass_tol": mass_tol,
        "truncate": bool(truncate),
        "random_state": random_state,
    }
    result_key = None
    if not _RESULTS["off"]:
        result_key = _result_key(
            db, law, names, fine, fixed, (nodes, w, levels, outside), nominal_point, wanted,
            settings, hyperparameters,
        )  # fmt: skip
    if result_key is not None:
        hit = _cache.load(
            "map-result", result_key, MAP_RESULT_FORMAT, check=lambda m: isinstance(m, StabilityMap)
        )
        if isinstance(hit, StabilityMap):
            hit._boundary_fn = _LazyBoundary(
                db, law, qoi, grid, design_point, nominal, n_nodes, hyperparameters, settings
            )
            hit._content_key = _result_digest(result_key)
            return hit
    models = fit_map_models(
        db,
        band=band,
        hyperparameters=hyperparameters,
        random_state=random_state,
    )
    crs = [_coarse(v, int(coarse)) for v in fine]
    k = nodes.shape[0]

    def points(cx: NDArray, cy: NDArray, law_nodes: NDArray) -> NDArray:
        gx, gy = np.meshgrid(cx, cy, indexing="ij")
        pts = np.empty((cx.size, cy.size, law_nodes.shape[0], space.dim))
        for j, nm in enumerate(space.names):
            if nm == names[0]:
                pts[..., j] = gx[..., None]
            elif nm == names[1]:
                pts[..., j] = gy[..., None]
            elif nm in law.names:
                pts[..., j] = law_nodes[:, law.names.index(nm)]
            else:
                pts[..., j] = fixed[nm] if nm in fixed else nominal_point[nm]
        return pts

    pts = points(crs[0], crs[1], nodes)
    shape = pts.shape[:3]
    u = space.to_unit(pts.reshape(-1, space.dim))
    half_sl, _, half_w = half_nodes(levels, w)
    fields: dict[str, NDArray] = {}

    def prob(clf: Any, name: str) -> None:
        lat = [_spline_to(m.reshape(shape), crs, fine) for m in classifier_latents(clf, u)]
        p, sur, node = regime_probability(lat, levels, w)
        fields[name] = p
        fields[name + "_error"] = np.minimum(np.hypot(sur, node), MAX_PROBABILITY_ERROR)

    prob(models.sustained, "p_sustained")
    if "p_stick" in wanted:
        prob(models.stick, "p_stick")
    scalars = {
        "mean_ssi": "ssi",
        "p_in_band": "time_in_band",
        "mean_rop": "rop",
        "peak_top_torque": "peak_top_torque",
    }
    scalar_models = dict(models.scalars)
    for extra in EXTRA_FIELDS:  # the database's own surrogate, the one `propagate` uses
        if extra in wanted:
            scalar_models[scalars[extra]] = fit_surrogate(
                db, scalars[extra], random_state=random_state
            )
    todo = [f for f in scalars if f in wanted]
    if "low_bit_speed" in wanted:
        # the quantile surrogate (a GP per principal component and regime) is the costliest:
        # it is evaluated on a coarser grid and interpolated linearly
        cq = [_coarse(v, max(4, int(coarse) // QUANTILE_COARSEN)) for v in fine]
        pq = points(cq[0], cq[1], nodes)
        scale = target_speed(space, getattr(db, "params", None), pq.reshape(-1, space.dim))
        q, q_err = _pooled_low_quantile(
            models.bit_speed,
            space.to_unit(pq.reshape(-1, space.dim)),
            scale,
            pq.shape[:3],
            w,
            low_level,
        )
        fields["low_bit_speed"] = np.maximum(_spline_to(q, cq, fine, k=1), 0.0)
        fields["low_bit_speed_error"] = np.maximum(_spline_to(q_err, cq, fine, k=1), 0.0)
    if todo:
        p_regime = classifier_proba(models.stick, u)
        root_n_eff = np.sqrt(_n_eff_grid(db, space, names, fine, law, nodes, fixed, nominal_point))
        for name in todo:
            mean, std = scalar_predict(scalar_models[scalars[name]], u, p_regime)
            mean = _spline_to(mean.reshape(shape), crs, fine)
            var = _spline_to((std**2).reshape(shape), crs, fine)
            if name == "p_in_band":
                mean = np.clip(mean, 0.0, 1.0)
            e = mean @ w
            e_half = mean[..., half_sl] @ half_w
            # propagate's rule for the surrogate error of a mean (`uqdrill.uq.propagate`): the
            # rms of the GP's sd over the law's nodes, at least its K-fold rmse, over the root
            # of the training samples inside the nodes' box (one at a design point off them)
            floor = float(getattr(scalar_models[scalars[name]], "cv_rmse_", 0.0))
            sur = np.maximum(np.sqrt(np.maximum(var, 0.0).mean(axis=-1)), floor) / root_n_eff
            fields[name] = e
            err = np.hypot(sur, np.abs(e - e_half))
            if name.startswith("p_"):
                err = np.minimum(err, MAX_PROBABILITY_ERROR)
            fields[name + "_error"] = err
    nom_nodes = np.array([[nominal_point[n] for n in law.names]])
    at_nominal = {
        n: (nominal_point[n] if n in law.names else fixed.get(n, nominal_point.get(n, np.nan)))
        for n in space.uncertain
    }
    slice_model = models.slice if models.slice and models.slice.matches(at_nominal) else None

    def nominal_latents(uu: NDArray) -> NDArray:
        if slice_model is not None:  # the deterministic model's own samples at this point
            cols = np.asarray(slice_model.columns, dtype=int)
            return classifier_latents(slice_model.classifier, uu[:, cols])[0]
        return classifier_latents(models.sustained, uu)[0]

    nu = space.to_unit(points(crs[0], crs[1], nom_nodes).reshape(-1, space.dim))
    nom = nominal_latents(nu).reshape(crs[0].size, crs[1].size, 1)
    nominal_latent = _spline_to(nom, crs, fine)[..., 0]

    def boundary_fn(axis: str, value: float, line: NDArray) -> NDArray:
        cx = np.array([value]) if axis == names[0] else line
        cy = line if axis == names[0] else np.array([value])
        uu = space.to_unit(points(cx, cy, nom_nodes).reshape(-1, space.dim))
        return nominal_latents(uu)

    ax0, ax1 = space.axis(names[0]), space.axis(names[1])
    info = {
        "law": law.describe({n: space.axis(n).units for n in law.names}),
        "law_means": {n: float(v) for n, v in _law_means(law).items()},
        "n_nodes": int(k),
        "coarse_grid": [int(crs[0].size), int(crs[1].size)],
        "mass_outside": outside,
        "truncated": bool(truncate and outside > 0),
        "error_method": ERROR_METHOD,
        "error_convention": "one standard error",
        "window_sigmas": WINDOW_SIGMAS,
        "low_level": low_level,
        "band": band,
        "n_samples": len(db),
        "n_law_samples": models.n_law_samples,
        "deterministic_boundary_from": (
            f"the classifier of the {slice_model.n} samples on the designed slice "
            f"{slice_model.values}"
            if slice_model is not None
            else "the classifier of the law's samples at the nominal point"
        ),
        "kernels_from": models.kernels_from,
        "surrogate_cv": models.cv,
    }
    result = StabilityMap(
        names[0],
        names[1],
        fine[0],
        fine[1],
        ax0.units,
        ax1.units,
        fields,
        nominal_latent,
        {n: float(nominal_point[n]) for n in law.names},
        fixed,
        info,
        boundary_fn,
    )
    if result_key is not None:
        _cache.store(
            "map-result",
            result_key,
            MAP_RESULT_FORMAT,
            dataclasses.replace(result, _boundary_fn=None),
        )
        result._content_key = _result_digest(result_key)
    return result


#: Version of a map result's computation in its cache key (with the package version).
MAP_RESULT_FORMAT = "map-result-1"
#: Version of the map's output files (netCDF, figures) in their cache keys.
MAP_OUTPUT_FORMAT = "map-output-1"
#: ``off``: `stability_map` neither reads nor writes map results (`_LazyBoundary` recomputes).
_RESULTS = {"off": False}


def _array_digest(*arrays: Any) -> str:
    import hashlib

    h = hashlib.sha256()
    for a in arrays:
        if a is None:
            h.update(b"none|")
            continue
        a = np.ascontiguousarray(np.asarray(a, dtype=float))
        h.update(f"{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _result_key(
    db: Any,
    law: JointLaw,
    names: Sequence[str],
    fine: list[NDArray],
    fixed: Mapping[str, float],
    quadrature: tuple[Any, Any, Any, float],
    nominal_point: Mapping[str, float],
    wanted: Sequence[str],
    settings: Mapping[str, Any],
    hyperparameters: Any,
) -> dict[str, Any] | None:
    """The cache key of a map: the database's content, its models' key, and every input of
    the evaluation (the law as it enters it: its names, description, quadrature nodes,
    weights and levels, means), None without content identity or with the cache off."""
    if not _cache.enabled():
        return None
    models = models_identity(
        db,
        band=settings["band"],
        hyperparameters=hyperparameters,
        random_state=settings["random_state"],
    )
    if models is None:
        return None
    space = db.space
    nodes, w, levels, outside = quadrature
    return {
        "models": models,
        "n_samples": len(db),
        "law": {
            "names": list(law.names),
            "describe": law.describe({n: space.axis(n).units for n in law.names}),
            "quadrature": _array_digest(nodes, w, levels),
            "outside": repr(float(outside)),
        },
        "nominal": {k: repr(float(v)) for k, v in nominal_point.items()},
        "grid": {"names": list(names), "values": _array_digest(*fine)},
        "fixed": {k: repr(float(v)) for k, v in fixed.items()},
        "fields": list(wanted),
        "settings": {k: repr(v) for k, v in settings.items()},
        "code": _cache.source_digest(*_RESULT_CODE),
    }


#: The modules whose code computes a map (their source is in the result's cache key).
_RESULT_CODE = (
    "uqdrill.maps._map",
    "uqdrill.maps._models",
    "uqdrill.maps._safe",
    "uqdrill.uq._nd",
    "uqdrill.uq._quadrature",
    "uqdrill.uq._fastgp",
    "uqdrill.uq._plaingp",
    "uqdrill.uq._propagate_nd",
    "uqdrill.uq._samples",
    "uqdrill.uq._joint",
)


def _result_digest(key: Mapping[str, Any]) -> str:
    import hashlib

    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:40]


class _LazyBoundary:
    """The deterministic boundary of a map read from the cache: the map is evaluated again
    (its models from the cache) on the first call, and its boundary function answers."""

    def __init__(self, db: Any, law: Any, qoi: Any, grid: Any, *rest: Any) -> None:
        self.args = (db, law, qoi, grid, *rest)
        self.fn: Any = None

    def __call__(self, axis: str, value: float, line: NDArray) -> NDArray:
        if self.fn is None:
            db, law, qoi, grid, design_point, nominal, n_nodes, hyper, settings = self.args
            _RESULTS["off"] = True
            try:
                m = stability_map(
                    db, law, qoi, grid=grid, design_point=design_point, nominal=nominal,
                    n_nodes=n_nodes, hyperparameters=hyper, **settings,
                )  # fmt: skip
            finally:
                _RESULTS["off"] = False
            self.fn = m._boundary_fn
        return np.asarray(self.fn(axis, value, line))


def _n_eff_grid(
    db: Any,
    space: Any,
    names: Sequence[str],
    fine: list[NDArray],
    law: JointLaw,
    nodes: NDArray,
    fixed: Mapping[str, float],
    nominal_point: Mapping[str, float],
) -> NDArray[np.float64]:
    """Per grid cell, the training samples inside the box of the law's nodes there (at least
    one): the ``n_eff`` of `uqdrill.uq.propagate`'s surrogate error of a mean."""
    train = space.to_unit(np.asarray(db.points, dtype=float))
    out = np.ones((fine[0].size, fine[1].size))
    # one point each, (dim,): the box of the law's nodes in the unit cube
    lo_law = space.to_unit(_fill(space, names, law, nodes.min(axis=0), fixed, nominal_point))[0]
    hi_law = space.to_unit(_fill(space, names, law, nodes.max(axis=0), fixed, nominal_point))[0]
    j0, j1 = space.names.index(names[0]), space.names.index(names[1])
    cx = space.to_unit(_axis_points(space, j0, fine[0]))[:, j0]
    cy = space.to_unit(_axis_points(space, j1, fine[1]))[:, j1]
    others = [j for j in range(space.dim) if j not in (j0, j1)]
    lo, hi = np.minimum(lo_law, hi_law), np.maximum(lo_law, hi_law)
    base = np.all((train[:, others] >= lo[others]) & (train[:, others] <= hi[others]), axis=1)
    if not base.any():
        return out
    for a, vx in enumerate(cx):
        on_x = base & (train[:, j0] == vx)
        if not on_x.any():
            continue
        for b, vy in enumerate(cy):
            out[a, b] = max(1.0, float(np.sum(on_x & (train[:, j1] == vy))))
    return out


def _fill(
    space: Any,
    names: Sequence[str],
    law: JointLaw,
    values: NDArray,
    fixed: Mapping[str, float],
    nominal_point: Mapping[str, float],
) -> NDArray[np.float64]:
    """One point of the space: the law's axes at ``values``, the grid axes at their lower
    bound (overwritten per cell), the others fixed."""
    pt = np.empty((1, space.dim))
    for j, nm in enumerate(space.names):
        if nm in law.names:
            pt[0, j] = values[law.names.index(nm)]
        elif nm in names:
            pt[0, j] = space.axis(nm).lo
        else:
            pt[0, j] = fixed[nm] if nm in fixed else nominal_point[nm]
    return pt


def _axis_points(space: Any, j: int, values: NDArray) -> NDArray[np.float64]:
    """Points of the space with axis ``j`` at ``values`` and every other axis at its lower
    bound (to map one axis to the unit cube)."""
    pts = np.array([[space.axis(n).lo for n in space.names]] * len(values), dtype=float)
    pts[:, j] = values
    return pts


def _fields(qoi: Any) -> tuple[str, ...]:
    if qoi is None:
        return MAP_FIELDS
    names = (qoi,) if isinstance(qoi, str) else tuple(qoi)
    bad = [n for n in names if n not in (*MAP_FIELDS, *EXTRA_FIELDS)]
    if bad:
        raise MapError(
            f"unknown map field(s) {', '.join(map(repr, bad))}; fields: {MAP_FIELDS + EXTRA_FIELDS}"
        )
    return tuple(dict.fromkeys(("p_sustained", *names)))


def _law_means(law: JointLaw) -> dict[str, float]:
    """Marginal means (midpoint rule on the quantile functions; draws under a copula)."""
    if law.independent:
        x = law.ppf(((np.arange(4001) + 0.5) / 4001)[:, None].repeat(law.dim, axis=1))
    else:
        x = law.rvs(20000, random_state=0)
    return {n: float(np.mean(x[:, j])) for j, n in enumerate(law.names)}


def _nominal(space: Any, law: JointLaw, nominal: Mapping[str, float] | None) -> dict[str, float]:
    out = _law_means(law)
    for name, value in dict(nominal or {}).items():
        if name not in law.names:
            raise MapError(f"nominal: {name!r} is not an axis of the law ({', '.join(law.names)})")
        out[name] = float(value)
    for name, value in out.items():
        axis = space.axis(name)
        if not (axis.lo <= value <= axis.hi):
            raise MapError(
                f"nominal {name}={value:g} lies outside the database's [{axis.lo:g}, {axis.hi:g}]"
            )
    return out
