"""The surrogates behind a stability map, fitted once per database, their kernels kept on disk.

A map needs two regime classifiers (sustained stick-slip, any stick phase after start-up:
`uqdrill.uq._nd.RegimeClassifier`), two regime-split scalar surrogates
(`uqdrill.uq._nd.ScalarSurrogate`, split by the any-stick regime): the SSI and the sample's time
fraction within a band about the target speed, and a surrogate of the sample's bit-speed law
(`uqdrill.uq._nd.QuantileSurrogate`: its quantile function over the analysis window relative
to the target speed, split by the sustained stick-slip regime, where the law changes shape:
an atom at zero speed and a wide spread against a narrow ripple about the target), from which
the map pools the law's low quantile.

Fitting the Gaussian processes' hyperparameters by maximum likelihood is most of the cost (a
minute or more for ~600 samples); conditioning on given hyperparameters is a Cholesky
factorisation. `fit_map_models` keeps the fitted models in the user's cache (`uqdrill._cache`,
keyed by the database's content hash, the band, the seed and the code version), so a later
process reads them back. A database may also ship a *pre-fit*: the fitted kernels (their
log-hyperparameters ``theta``) in a small JSON file next to it, ``<database>.map.json``, used
only when its ``content`` hash is the database's; a first map then conditions on them instead
of fitting them. That file is read, never written, next to a database (``hyperparameters``
names a file to write). The K-fold models of the classifiers (the jackknife error of a
probability) are conditioned on the full fit's kernel too.

A *designed slice* — at least `MIN_SLICE` samples sharing their uncertain coordinates exactly,
e.g. the boundary samples that ``pipelines/map.py refine-slice`` runs at the nominal ``a1`` — is a
deterministic experiment of its own: it gets its own classifier of sustained stick-slip over
the other axes (the deterministic boundary at that point of the law). The surrogates of the
law are fitted on every sample, the slice's too (`uqdrill.uq._samples`: against eleven
bisected thresholds, P(sustained stick-slip) errs by 0.012 rms with the slice, 0.040 without).
The regime classifiers and the SSI's surrogate are the database's own
(`uqdrill.uq.fit_surrogate`), the ones `uqdrill.uq.propagate` answers with at a point.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import uqdrill._cache as _cache
from uqdrill.uq import fit_surrogate
from uqdrill.uq.surrogates import (
    MIN_SLICE,
    QuantileSurrogate,
    RegimeClassifier,
    ScalarSurrogate,
    database_key,
    find_slice,
    plainify,
)
from uqdrill.uq.surrogates import gp_kernel as _gp_kernel

__all__ = [
    "MapModels",
    "SliceModel",
    "bit_speed_rows",
    "fit_map_models",
    "models_identity",
    "sample_speed_stats",
    "target_speed",
]

#: Scalar surrogates of a map: name -> unit.
MAP_SCALARS = {"ssi": "1", "time_in_band": "1"}
#: Levels ``(k + 1/2) / N`` of the per-sample bit-speed quantile functions of a map.
N_SPEED_LEVELS = 100
#: Relative tolerance within which a nominal point is on the slice.
SLICE_RTOL = 1e-3
_FORMAT = "uqdrill-map-hyperparameters"
#: Version of the map's fitting rule in the cache keys (with the package version).
MAP_FORMAT = "map-2"
_CACHE: dict[tuple, MapModels] = {}


@dataclass
class MapModels:
    """Fitted surrogates of one database (unit-cube inputs of its space).

    Attributes
    ----------
    sustained, stick : RegimeClassifier
        Regime of sustained stick-slip / of any stick phase after start-up.
    scalars : dict of str -> ScalarSurrogate
        ``"ssi"``, ``"time_in_band"`` (the sample's time fraction with
        ``|omega - omega_target| <= band * omega_target``).
    bit_speed : QuantileSurrogate
        The sample's law of the bit speed over its analysis window relative to its target
        speed (quantile functions at ``N_SPEED_LEVELS`` levels, divided by the target speed:
        multiply by `target_speed` of the points), split by the sustained stick-slip regime.
    band : float
    kernels_from : str
        ``"file"`` (hyperparameters read from ``<database>.map.json``) or ``"fit"``.
    """

    sustained: RegimeClassifier
    stick: RegimeClassifier
    scalars: dict[str, ScalarSurrogate]
    bit_speed: QuantileSurrogate
    band: float
    kernels_from: str = "fit"
    cv: dict[str, float] = field(default_factory=dict)
    slice: SliceModel | None = None
    n_law_samples: int = 0


@dataclass
class SliceModel:
    """Sustained stick-slip on a designed slice of the database.

    Attributes
    ----------
    values : dict of str -> float
        The uncertain axes' values the slice's samples share (SI).
    columns : list of int
        Columns of the space (the other axes) the classifier is fitted over, unit cube.
    classifier : RegimeClassifier
    n : int
        Samples on the slice.
    """

    values: dict[str, float]
    columns: list[int]
    classifier: RegimeClassifier
    n: int

    def matches(self, point: dict[str, float], rtol: float = SLICE_RTOL) -> bool:
        """Whether ``point`` (uncertain axis -> value) is the slice's (relative ``rtol``)."""
        return all(
            name in point and abs(point[name] - v) <= rtol * max(abs(v), 1e-300)
            for name, v in self.values.items()
        )


def _fingerprint(db: Any, band: float) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(np.asarray(db.points, dtype=float)).tobytes())
    for name in ("sustained_stick_slip", "stick_slip"):
        h.update(np.asarray(db.derived(name), dtype=bool).tobytes())
    h.update(f"{band!r} {N_SPEED_LEVELS} {MIN_SLICE} all-samples".encode())
    return h.hexdigest()


def _target_speed(db: Any) -> NDArray[np.float64]:
    """``(n,)`` top-drive target speed of each sample, rad/s (an axis, or the parameter set's)."""
    return target_speed(db.space, getattr(db, "params", None), np.asarray(db.points, float))


def target_speed(space: Any, params: Any, points: NDArray) -> NDArray[np.float64]:
    """``(m,)`` top-drive target speed (rad/s) at ``(m, d)`` points (SI) of ``space``: the
    ``top_drive.omega_target`` axis, or the parameter set's value."""
    for j, axis in enumerate(space.axes):
        if axis.path == "top_drive.omega_target":
            return np.asarray(points, dtype=float)[:, j]
    if params is None:
        raise ValueError(
            "the database has no top_drive.omega_target axis and no parameter set to read the "
            "target speed from"
        )
    return np.full(len(points), float(params.top_drive.omega_target))


def sample_speed_stats(
    db: Any, low_level: float = 0.05, band: float = 0.1
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per sample: the ``low_level`` quantile of the bit speed over the analysis window (rad/s)
    and the time fraction with ``|omega - omega_target| <= band omega_target``.

    Compact databases give them from their stored quantile functions (linear between levels);
    full ones from the bit-speed channel over each sample's window.
    """
    target = _target_speed(db)
    lo, hi = (1.0 - band) * target, (1.0 + band) * target
    if "bit_speed" in getattr(db, "channels", ()):
        t = np.asarray(db.t)
        w = np.asarray(db.derived("window"), dtype=float)
        speed = np.asarray(db.channel("bit_speed"), dtype=float)
        q_low = np.empty(len(db))
        frac = np.empty(len(db))
        for i in range(len(db)):
            sel = (t >= w[i, 0] - 1e-9) & (t <= w[i, 1] + 1e-9)
            x = speed[i, sel]
            q_low[i] = np.quantile(x, low_level)
            frac[i] = np.mean((x >= lo[i]) & (x <= hi[i]))
        return q_low, frac
    q = np.asarray(db.quantiles("bit_speed"), dtype=float)
    levels = np.asarray(db.quantile_levels, dtype=float)
    q_low = np.array([np.interp(low_level, levels, row) for row in q])
    frac = np.array(
        [
            np.interp(hi[i], q[i], levels, left=0.0, right=1.0)
            - np.interp(lo[i], q[i], levels, left=0.0, right=1.0)
            for i in range(len(db))
        ]
    )
    return q_low, np.clip(frac, 0.0, 1.0)


def bit_speed_rows(db: Any, n_levels: int = N_SPEED_LEVELS) -> NDArray[np.float64]:
    """``(n, n_levels)`` per sample: the bit speed's quantiles over its analysis window at the
    levels ``(k + 1/2) / n_levels`` (rad/s), the rows `QuantileSurrogate` is fitted on.

    Compact databases give them from their stored quantile functions (linear between levels);
    full ones from the bit-speed channel over each sample's window (inverted empirical CDF).
    """
    target = (np.arange(n_levels) + 0.5) / n_levels
    if "bit_speed" in getattr(db, "channels", ()):
        t = np.asarray(db.t)
        w = np.asarray(db.derived("window"), dtype=float)
        speed = np.asarray(db.channel("bit_speed"), dtype=float)
        rows = np.empty((len(db), n_levels))
        for i in range(len(db)):
            sel = (t >= w[i, 0] - 1e-9) & (t <= w[i, 1] + 1e-9)
            rows[i] = np.quantile(speed[i, sel], target, method="inverted_cdf")
        return rows
    q = np.asarray(db.quantiles("bit_speed"), dtype=float)
    levels = np.asarray(db.quantile_levels, dtype=float)
    return np.array([np.interp(target, levels, row) for row in q])


def _hyper_path(db: Any) -> Path | None:
    path = getattr(db, "path", None)
    return None if path is None else Path(str(path) + ".map.json")


def _theta(gp: Any) -> list[float] | None:
    return None if gp is None else [float(v) for v in gp.kernel_.theta]


def _kernel(theta: list[float] | None, dim: int) -> Any:
    if theta is None:
        return None
    return _gp_kernel(dim).clone_with_theta(np.asarray(theta, dtype=float))


def _scalar_thetas(sur: ScalarSurrogate) -> dict[str, list[float] | None]:
    return {str(g): _theta(getattr(part, "model_", None)) for g, part in sur.parts_.items()}


def _quantile_thetas(sur: QuantileSurrogate) -> dict[str, list[list[float] | None]]:
    return {
        str(g): [_theta(getattr(r, "model_", None)) for r in regs]
        for g, (_, regs) in sur.parts_.items()
    }


def _quantile_kernels(thetas: dict[str, list[Any]], dim: int) -> dict[tuple[bool, int], Any]:
    out = {}
    for g in (True, False):
        for j, theta in enumerate(thetas.get(str(g), [])):
            if theta is not None:
                out[(g, j)] = _kernel(theta, dim)
    return out


def fit_map_models(
    db: Any,
    *,
    band: float = 0.1,
    hyperparameters: str | os.PathLike[str] | None | bool = True,
    random_state: int = 0,
) -> MapModels:
    """Fit (or take from the in-process cache) the surrogates of a map over ``db``.

    Parameters
    ----------
    db
        A sweep database (`uqdrill.sweep.SweepDatabase`) or a reader with ``space``,
        ``points``, ``derived`` and ``quantiles``/``channel``.
    band
        Half-width of the band about the target speed, relative.
    hyperparameters
        True (default): condition on the kernels of the pre-fit ``<database>.map.json`` when
        its content hash is the database's, else fit them (nothing is written next to the
        database); a path: the same with that file, written when it does not match; False/
        None: always fit the kernels. Either way the fitted models are kept in the user's
        cache (`uqdrill._cache`) unless it is off.
    """
    path = _hyper_file(db, hyperparameters)
    key, disk_key, stored, fingerprint, content = _models_key(
        db, band, hyperparameters, random_state
    )
    if key in _CACHE:
        return _CACHE[key]

    def fit() -> MapModels:
        write = None if hyperparameters is True else path  # never beside the database unasked
        # every GP as arrays (`uqdrill.uq.surrogates.plainify`): read back without scikit-learn
        return plainify(
            _fit_map_models(db, band, random_state, stored, write, fingerprint, content)
        )

    models = _cache.fitted(
        "map-models",
        disk_key,
        fit,
        fmt=MAP_FORMAT,
        check=lambda m: isinstance(m, MapModels) and m.n_law_samples == len(db),
    )
    _CACHE[key] = models
    return models


def _hyper_file(db: Any, hyperparameters: Any) -> Path | None:
    if hyperparameters is True:
        return _hyper_path(db)
    if hyperparameters in (False, None):
        return None
    return Path(hyperparameters)


def _models_key(
    db: Any, band: float, hyperparameters: Any, random_state: int
) -> tuple[tuple[Any, ...], dict[str, Any] | None, dict[str, Any] | None, str, str | None]:
    """``(memory key, cache-file key or None, stored kernels, fingerprint, content hash)``."""
    path = _hyper_file(db, hyperparameters)
    content = _cache.database_identity(db)
    fingerprint = _fingerprint(db, band)
    stored = _read_hyper(path, fingerprint, content)
    key = (database_key(db), band, random_state, _kernels_digest(stored))
    disk_key = None
    if key[0][0] == "content":
        disk_key = {
            "database": key[0][1],
            "band": band,
            "random_state": random_state,
            "kernels": key[3],
            "rule": f"{N_SPEED_LEVELS} {MIN_SLICE} all-samples",
        }
    return key, disk_key, stored, fingerprint, content


def models_identity(
    db: Any, *, band: float = 0.1, hyperparameters: Any = True, random_state: int = 0
) -> dict[str, Any] | None:
    """What selects the map's fitted models of ``db`` (the key of their cache entry), None for
    a database without content identity: the part of a map result's cache key
    (`uqdrill.maps.stability_map`) that the models make."""
    return _models_key(db, band, hyperparameters, random_state)[1]


def _kernels_digest(stored: dict[str, Any] | None) -> str:
    """What the kernels come from, in the cache key: ``fit`` or a hash of the stored ones."""
    if stored is None:
        return "fit"
    text = json.dumps(stored, sort_keys=True)
    return "file:" + hashlib.sha256(text.encode()).hexdigest()[:16]


def _fit_map_models(
    db: Any,
    band: float,
    random_state: int,
    stored: dict[str, Any] | None,
    path: Path | None,
    fingerprint: str,
    content: str | None,
) -> MapModels:
    dim = db.space.dim
    u_all = db.space.to_unit(db.points)
    sus_all = np.asarray(db.derived("sustained_stick_slip"), dtype=bool)
    on_slice, slice_values, columns = find_slice(db.space, np.asarray(db.points, dtype=float))
    keep = np.ones_like(on_slice)  # the law's surrogates see every sample (uqdrill.uq._samples)
    u, sus = u_all[keep], sus_all[keep]
    stk = np.asarray(db.derived("stick_slip"), dtype=bool)[keep]
    _, frac = sample_speed_stats(db, band=band)
    values = {"time_in_band": frac[keep]}  # the SSI's surrogate is the database's own
    rows = (bit_speed_rows(db) / _target_speed(db)[:, None])[keep]
    u_slice, sus_slice = u_all[on_slice][:, columns], sus_all[on_slice]
    # the regime classifiers and the SSI's surrogate are the database's own
    # (`uqdrill.uq.fit_surrogate`), the ones `uqdrill.uq.propagate` answers with at a point
    sustained = fit_surrogate(db, "sustained_stick_slip", random_state=random_state)
    stick = fit_surrogate(db, "stick_slip", random_state=random_state)
    if stored is None:
        clf_s, clf_k = sustained, stick
        thetas: dict[str, Any] = {}
        for name, y in values.items():
            sur = ScalarSurrogate("gp", random_state=random_state).fit(
                u, y, stk, classifier=clf_k, estimate_error=False
            )
            thetas[name] = _scalar_thetas(sur)
        speed = QuantileSurrogate(random_state).fit(
            u, rows, sus, classifier=clf_s, estimate_error=False
        )
        thetas["bit_speed"] = _quantile_thetas(speed)
        if on_slice.any():
            clf_sl = RegimeClassifier(random_state).fit(u_slice, sus_slice, estimate_error=False)
            thetas["sustained_slice"] = _theta(clf_sl.model_)
        source = "fit"
    else:
        thetas, source = stored, "file"
    scalars = {"ssi": fit_surrogate(db, "ssi", random_state=random_state)}
    for name, y in values.items():
        kernels = {g: _kernel(thetas[name].get(str(g)), dim) for g in (True, False)}
        scalars[name] = ScalarSurrogate("gp", random_state=random_state, kernels=kernels).fit(
            u, y, stk, classifier=stick
        )
    bit_speed = QuantileSurrogate(
        random_state, kernels=_quantile_kernels(thetas["bit_speed"], dim)
    ).fit(u, rows, sus, classifier=sustained)
    cv = {
        "sustained_misclassification": float(sustained.cv_error_),
        "stick_misclassification": float(stick.cv_error_),
        **{f"{n}_rmse": float(s.cv_rmse_) for n, s in scalars.items()},
        "bit_speed_law_ks": float(bit_speed.cv_ks_),
    }
    slice_model = None
    if on_slice.any():
        theta = thetas.get("sustained_slice")
        clf = RegimeClassifier(random_state, kernel=_kernel(theta, len(columns)))
        slice_model = SliceModel(
            slice_values, columns, clf.fit(u_slice, sus_slice), int(on_slice.sum())
        )
        cv["slice_sustained_misclassification"] = float(slice_model.classifier.cv_error_)
    models = MapModels(
        sustained, stick, scalars, bit_speed, band, source, cv, slice_model, int(keep.sum())
    )
    if stored is None and path is not None:
        _write_hyper(path, fingerprint, content, thetas, len(db))
    return models


def _read_hyper(path: Path | None, fingerprint: str, content: str | None) -> dict[str, Any] | None:
    """The stored kernels of a pre-fit file, if it is the database's: its ``content`` hash
    (`uqdrill._cache.database_identity`) for a database file, else (a reader without a file)
    its ``fingerprint`` of the points and flags."""
    if path is None or not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != _FORMAT:
        return None
    if content is not None and data.get("content") != content:
        return None
    if data.get("fingerprint") != fingerprint or not isinstance(data.get("kernels"), dict):
        return None
    return dict(data["kernels"])


def _write_hyper(
    path: Path, fingerprint: str, content: str | None, thetas: dict[str, Any], n: int
) -> None:
    data = {
        "format": _FORMAT,
        "description": "log-hyperparameters (scikit-learn kernel theta) of the stability-map "
        "surrogates of a database; used only for the database whose content hash it gives",
        "n_samples": n,
        "content": content,
        "fingerprint": fingerprint,
        "kernels": thetas,
    }
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(json.dumps(data, indent=1))
        os.replace(tmp, path)
    except OSError:  # a read-only folder: the kernels are refitted next time
        tmp.unlink(missing_ok=True)


def scalar_predict(
    sur: ScalarSurrogate, u: NDArray, p: NDArray
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """`ScalarSurrogate.predict` with the regime probability ``p`` given (computed once for
    all scalar surrogates that share the classifier): the regime mixture of the two GPs."""
    from uqdrill.uq.surrogates import gp_mean_std

    def part(g: bool) -> tuple[NDArray, NDArray]:
        reg = sur.parts_[g]
        if reg.const_ is not None:
            return np.full(u.shape[0], reg.const_[0]), np.full(u.shape[0], reg.const_[1])
        return gp_mean_std(reg.model_, u)

    return sur.mixture(p, part(True), part(False))


def classifier_proba(clf: RegimeClassifier, u: NDArray) -> NDArray[np.float64]:
    """``Phi(mu / sigma)`` at ``(m, d)`` points (`RegimeClassifier.predict_proba`)."""
    return np.asarray(clf.predict_proba(u), dtype=float)
