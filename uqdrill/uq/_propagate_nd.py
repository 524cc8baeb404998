"""The regime-split surrogates of a database, and the propagation of a joint law through them.

`fit_surrogate` fits (once per database and QoI) the surrogate of a QoI over the database's
unit cube; `propagate_nd`, the ``gp``/``pce`` methods of `uqdrill.uq.propagate`, integrates it
over the quadrature nodes of the input law (design axes fixed at ``design_point``) and returns
the output law as a `PropagatedDistribution`, with the surrogate's own error and the
quadrature's in ``info``. `sobol` gives the Sobol indices of a scalar QoI on the same
surrogate. Fitted surrogates are cached per database content (`uqdrill._cache`: a hash of its
samples), QoI, method, settings, fitting rule (`FIT_FORMAT`) and package version, in memory
and in the user's cache folder (``$UQDRILL_CACHE`` overrides it, ``off`` switches it off), so
a second law, in this process or a later one, costs only the quadrature. `prefit` fits every
surrogate the commands ask of a database ahead of time.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

import uqdrill._cache as _cache
import uqdrill.uq._prefit as _prefit
from uqdrill._types import QoI, SweepReader
from uqdrill.uq._durations_nd import DurationSurrogate
from uqdrill.uq._joint import JointLaw
from uqdrill.uq._nd import (
    FLAG_QOIS,
    ND_METHODS,
    SCALAR_QOIS,
    QuantileSurrogate,
    RegimeClassifier,
    ScalarSurrogate,
    quantile_rows,
)
from uqdrill.uq._plaingp import plainify
from uqdrill.uq._propagated import PropagatedDistribution
from uqdrill.uq._quadrature import classifier_latents, half_nodes, law_nodes, regime_probability

__all__ = ["fit_surrogate", "prefit", "propagate_nd", "sobol"]

#: Quantile levels per sample of a pooled channel.
N_LEVELS = 200
#: Draws of the input law by default.
N_DRAWS = 4000
_CACHE: dict[tuple[Any, ...], Any] = {}
#: Readers without a content identity, by `id` (kept to tell a reused id from its reader).
_OWNERS: dict[tuple[Any, ...], weakref.ref[Any]] = {}
#: Version of the fitting rule in the cache keys: a surrogate fitted by another rule is refitted.
FIT_FORMAT = "fit-4"
#: The modules whose code makes a surrogate's training data and fits its kernels: their
#: digest keys the shipped pre-fits (`uqdrill.uq._prefit`).
FIT_MODULES = ("uqdrill.uq._nd", "uqdrill.uq._propagate_nd")


def database_key(db: Any) -> tuple[Any, ...]:
    """What identifies a database's samples: ``("content", hash, n)`` for a database file
    (`uqdrill._cache.database_identity`, when the cache is on), else ``("object", id, n)``
    (this process only)."""
    ident = _cache.database_identity(db) if _cache.enabled() else None
    if ident is not None:
        return ("content", ident, len(db))
    return ("object", id(db), len(db))


def _memo_get(key: tuple[Any, ...], db: Any) -> Any:
    model = _CACHE.get(key)
    if model is not None and key[0][0] == "object":
        owner = _OWNERS.get(key)
        if owner is None or owner() is not db:  # another reader now has that id
            _CACHE.pop(key, None)
            return None
    return model


def _memo_put(key: tuple[Any, ...], db: Any, model: Any) -> None:
    if key[0][0] == "object":
        try:
            _OWNERS[key] = weakref.ref(db)
        except TypeError:  # a reader that cannot be referenced weakly is not kept
            return
    _CACHE[key] = model


def _disk_key(key: tuple[Any, ...]) -> dict[str, Any] | None:
    """The cache-file key of a memory key, None for a reader without content identity."""
    if key[0][0] != "content":
        return None
    return {"database": key[0][1], "n": key[0][2], "fit": [repr(k) for k in key[1:]]}


_EXPECTED: dict[str, type[Any]] = {
    "classifier": RegimeClassifier,
    "scalar": ScalarSurrogate,
    "quantile": QuantileSurrogate,
    "durations": DurationSurrogate,
}


def _cached_fit(kind: str, key: tuple[Any, ...], db: Any, fit: Callable[[], Any]) -> Any:
    """The surrogate of ``key`` from memory, the user's cache (`uqdrill._cache`), or ``fit()``."""
    model = _memo_get(key, db)
    if model is not None:
        return model
    cls: type[Any] = _EXPECTED[kind]

    def check(obj: Any) -> bool:  # the class asked for, fitted on as many samples
        if not isinstance(obj, cls):
            return False
        if kind == "durations":
            return int(np.size(obj.classes_)) == len(db)
        clf = obj if kind == "classifier" else obj.classifier_
        return int(np.size(clf.cv_wrong_)) == len(db)

    def fit_plain() -> Any:  # evaluated from arrays: reading it back needs no scikit-learn
        return plainify(fit())

    model = _cache.fitted(
        f"surrogate-{kind}", _disk_key(key), fit_plain, fmt=FIT_FORMAT, check=check
    )
    _memo_put(key, db, model)
    return model


def _qoi_name(qoi: Any) -> str:
    if isinstance(qoi, str):
        return qoi
    from uqdrill.uq.qoi import StickDurations

    if isinstance(qoi, StickDurations):
        return "stick_durations"
    name = getattr(qoi, "name", None)
    if name is None:
        raise TypeError(f"qoi must be a name, a PooledChannel or StickDurations, got {qoi!r}")
    return f"pooled:{name}"


def _durations(db: Any, qoi: Any) -> list[NDArray[np.float64]]:
    """Each sample's stick-phase durations (s; empty without stick phase), censored phases as
    the QoI says (dropped with ``include_censored=False`` unless a sample has no other)."""
    durations = db.stick_durations
    censored = getattr(db, "stick_censored", [None] * len(durations))
    out = []
    for d, c in zip(durations, censored, strict=True):
        d = np.asarray(d, dtype=float).ravel()
        if c is not None and not qoi.include_censored:
            keep = ~np.asarray(c, bool).ravel()
            d = d[keep] if keep.any() else d
        out.append(d)
    return out


def _window(db: Any) -> tuple[float, float]:
    w = np.asarray(db.derived("window"), dtype=float)
    return float(np.median(w[:, 0])), float(np.median(w[:, 1]))


def _window_mean(db: Any, channel: str) -> NDArray[np.float64]:
    """Per-sample mean of a channel over the analysis window (from quantiles when compact)."""
    if channel in getattr(db, "channels", ()):
        t = np.asarray(db.t)
        t0, t1 = _window(db)
        sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
        values = np.asarray(db.channel(channel), dtype=float)[:, sel]
        mean: NDArray[np.float64] = values.mean(axis=1)
        return mean
    q = np.asarray(db.quantiles(channel), dtype=float)
    levels = np.asarray(db.quantile_levels)
    from_quantiles: NDArray[np.float64] = np.trapezoid(q, levels, axis=1)
    return from_quantiles


#: Quantile level of the top-drive torque that stands for its peak (`peak_top_torque`).
PEAK_LEVEL = 0.99


def _window_quantile(db: Any, channel: str, level: float) -> NDArray[np.float64]:
    """Each sample's ``level`` quantile of ``channel`` over the analysis window."""
    if channel in getattr(db, "channels", ()):
        t = np.asarray(db.t)
        t0, t1 = _window(db)
        sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
        values = np.asarray(db.channel(channel), dtype=float)[:, sel]
        out: NDArray[np.float64] = np.quantile(values, level, axis=1)
        return out
    q = np.asarray(db.quantiles(channel), dtype=float)
    levels = np.asarray(db.quantile_levels)
    return np.array([np.interp(level, levels, row) for row in q])


def _scalar_values(db: Any, name: str) -> NDArray[np.float64]:
    if name == "mean_bit_speed":
        return _window_mean(db, "bit_speed")
    if name == "rop":
        return _window_mean(db, "rop")
    if name == "peak_top_torque":
        return _window_quantile(db, "top_torque", PEAK_LEVEL)
    return np.asarray(db.derived(name), dtype=float)


def _pooled_rows(db: Any, qoi: Any) -> NDArray[np.float64]:
    """``(n, N_LEVELS)`` quantile rows of a pooled channel per sample."""
    name = qoi.name
    if name in getattr(db, "channels", ()):
        t = np.asarray(db.t)
        t_end = t[-1] if qoi.t_end is None else qoi.t_end
        sel = (t >= qoi.t_start - 1e-9) & (t <= t_end + 1e-9)
        return quantile_rows(np.asarray(db.channel(name), dtype=float)[:, sel], N_LEVELS)
    q = np.asarray(db.quantiles(name), dtype=float)  # compact: the analysis window
    levels = np.asarray(db.quantile_levels)
    target = (np.arange(N_LEVELS) + 0.5) / N_LEVELS
    return np.array([np.interp(target, levels, row) for row in q])


def fit_regime_classifier(
    u: NDArray[np.float64], flag: NDArray[np.bool_], random_state: int = 0
) -> RegimeClassifier:
    """The regime classifier of ``flag`` over the unit points ``u``: hyperparameters by maximum
    likelihood, then the K-fold models of its error conditioned on them (the rule every
    surrogate of a database and the stability map share)."""
    first = RegimeClassifier(random_state).fit(u, flag, estimate_error=False)
    if first.model_ is None:  # every sample in one regime
        return RegimeClassifier(random_state).fit(u, flag)
    return RegimeClassifier(random_state, kernel=first.model_.kernel_).fit(u, flag)


def fit_surrogate(
    db: SweepReader,
    qoi: str | QoI[Any],
    *,
    method: str = "gp",
    regime: str = "stick_slip",
    random_state: int = 0,
) -> Any:
    """Fit (or take from the cache) the surrogate of ``qoi`` over the database's space.

    Returns a `RegimeClassifier` for a flag QoI, a `ScalarSurrogate` for another scalar QoI,
    a `QuantileSurrogate` for a pooled channel (`uqdrill.uq.PooledChannel`), a
    `DurationSurrogate` for `uqdrill.uq.StickDurations`. Every surrogate is fitted on the
    database's samples of the input law (a designed slice left out, `uqdrill.uq._samples`),
    the same ones the stability map's are.
    """
    if method not in ND_METHODS:
        raise ValueError(f"method={method!r} must be one of {ND_METHODS}")
    name = _qoi_name(qoi)
    if not name.startswith("pooled:") and name not in (*SCALAR_QOIS, "stick_durations"):
        raise ValueError(
            f"unknown QoI {name!r}; scalar QoIs: {', '.join(SCALAR_QOIS)}, a PooledChannel or "
            "StickDurations"
        )
    if len(db) < 10:
        raise ValueError(f"the database has {len(db)} samples; an N-D surrogate needs >= 10")
    what = name if isinstance(qoi, str) else repr(qoi)
    if name == "stick_durations":
        what += f":v{DurationSurrogate.FORMAT}"  # a model of another FORMAT is refitted
    if name.startswith("pooled:"):
        what += f":v{getattr(QuantileSurrogate, 'FORMAT', 1)}"
    dbk = database_key(db)
    key = (dbk, what, method, regime, random_state)
    model = _memo_get(key, db)
    if model is not None:
        return model
    u = db.space.to_unit(db.points)

    def classifier(flag_name: str) -> RegimeClassifier:
        def fit() -> RegimeClassifier:
            values = np.asarray(db.derived(flag_name), dtype=bool)
            what = {"fit": ["classifier", flag_name, repr(random_state)]}
            stored = _prefit.stored_kernels(db, "classifier", what, FIT_MODULES)
            if stored is not None and stored["kernel"] is not None:
                return RegimeClassifier(random_state, kernel=stored["kernel"]).fit(u, values)
            clf = fit_regime_classifier(u, values, random_state)
            _prefit.note(db, "classifier", what, FIT_MODULES, {"kernel": clf.kernel})
            return clf

        clf_key = (dbk, "classifier", flag_name, random_state)
        return _cached_fit("classifier", clf_key, db, fit)  # type: ignore[no-any-return]

    if name in FLAG_QOIS:
        return classifier(name)

    entry = {"fit": [repr(k) for k in key[1:]]}  # what selects the fit, in a pre-fit

    def fit() -> Any:
        flags = np.asarray(db.derived(regime), dtype=bool)
        clf = classifier(regime)
        if name == "stick_durations":
            # "no stick phase" (an atom) by a classifier of its own, then duration classes
            # (the branches of the limit cycle) and a pooled law per class
            durs = _durations(db, qoi)
            has = np.array([d.size > 0 for d in durs])
            if has.sum() < 2:
                raise ValueError("fewer than 2 samples have stick phases: no duration law to fit")
            has_clf = (
                clf if np.array_equal(has, flags) else fit_regime_classifier(u, has, random_state)
            )
            return DurationSurrogate(random_state).fit(u, durs, has_classifier=has_clf)
        if name.startswith("pooled:"):
            rows = _pooled_rows(db, qoi)
            stored = _prefit.stored_kernels(db, "quantile", entry, FIT_MODULES)
            if stored is not None:
                return QuantileSurrogate(random_state, kernels=stored).fit(
                    u, rows, flags, classifier=clf
                )
            quantile = QuantileSurrogate(random_state).fit(u, rows, flags, classifier=clf)
            _prefit.note(db, "quantile", entry, FIT_MODULES, quantile.fitted_kernels())
            return quantile
        stored = (
            _prefit.stored_kernels(db, "scalar", entry, FIT_MODULES) if method == "gp" else None
        )
        scalar = ScalarSurrogate(method, random_state=random_state, kernels=stored).fit(
            u, _scalar_values(db, name), flags, classifier=clf
        )
        if stored is None and method == "gp":
            _prefit.note(db, "scalar", entry, FIT_MODULES, scalar.fitted_kernels())
        return scalar

    kind = (
        "durations"
        if name == "stick_durations"
        else "quantile"
        if name.startswith("pooled:")
        else "scalar"
    )
    return _cached_fit(kind, key, db, fit)


#: What `prefit` fits by default: the QoIs the commands answer most.
PREFIT_QOIS = ("stick_slip", "sustained_stick_slip", "ssi", "mean_bit_speed")


def prefit(
    db: SweepReader,
    qois: Any = None,
    *,
    methods: tuple[str, ...] = ("gp",),
    random_state: int = 0,
) -> dict[str, Any]:
    """Fit the surrogates of ``db`` now, so that later commands read them from the cache.

    ``qois``: names, `uqdrill.uq.PooledChannel` or `uqdrill.uq.StickDurations` (default the
    regime flags, the SSI, the mean bit speed, the pooled bit speed and the stick durations:
    those the database's samples can answer). Returns ``{qoi: surrogate}``; a QoI the
    database cannot answer (e.g. no sample with a stick phase) is left out.
    """
    from uqdrill.uq.qoi import PooledChannel, StickDurations

    wanted: list[Any] = list(qois) if qois is not None else [*PREFIT_QOIS]
    if qois is None:
        wanted += [PooledChannel("bit_speed"), StickDurations()]
    out: dict[str, Any] = {}
    for qoi in wanted:
        for method in methods:
            try:
                model = fit_surrogate(db, qoi, method=method, random_state=random_state)
            except ValueError:
                if qois is not None:
                    raise
                continue
            out[_qoi_name(qoi) if len(methods) == 1 else f"{_qoi_name(qoi)}:{method}"] = model
    return out


def _check_law(
    db: Any, law: JointLaw, design_point: Mapping[str, float] | None
) -> dict[str, float]:
    """The fixed axes, after checking that the law and ``design_point`` cover the space."""
    space = db.space
    fixed = dict(design_point or {})
    for name in fixed:
        space.axis(name)  # raises for an unknown axis
    for name in law.names:
        if name not in space.names:
            raise ValueError(
                f"the law's parameter {name!r} is not an axis of the database "
                f"(axes: {', '.join(space.names)})"
            )
        if name in fixed:
            raise ValueError(f"{name!r} is both drawn from the law and fixed in design_point")
        if space.axis(name).role == "design":
            raise ValueError(
                f"{name!r} is a design axis: it is conditioned on, never integrated; fix it "
                f"with design_point={{'{name}': value}}"
            )
    missing = [n for n in space.names if n not in law.names and n not in fixed]
    if missing:
        raise ValueError(
            f"axes {', '.join(missing)} are neither in the law nor fixed: give them a law or "
            "a value in design_point"
        )
    return fixed


def law_points(
    db: Any,
    law: JointLaw,
    design_point: Mapping[str, float] | None,
    n_nodes: int,
    random_state: Any,
    mass_tol: float,
    truncate: bool,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None, float]:
    """``(points (K, d) of the space, weights (K,), levels (K,) or None, mass outside)``: the
    quadrature nodes of the law (`uqdrill.uq._quadrature.law_nodes`), fixed axes filled."""
    fixed = _check_law(db, law, design_point)
    space = db.space
    nodes, w, levels, outside = law_nodes(
        space, law, n_nodes, mass_tol=mass_tol, truncate=truncate, seed=random_state
    )
    points = np.empty((nodes.shape[0], space.dim))
    for j, name in enumerate(space.names):
        if name in fixed:
            points[:, j] = float(fixed[name])
        else:
            points[:, j] = nodes[:, law.names.index(name)]
    space.check_points(points)
    return points, w, levels, outside


def propagate_nd(
    db: SweepReader,
    law: JointLaw,
    qoi: Any,
    *,
    method: str = "gp",
    design_point: Mapping[str, float] | None = None,
    n_draws: int = N_DRAWS,
    random_state: Any = 0,
    mass_tol: float = 1e-3,
    truncate: bool = False,
) -> PropagatedDistribution:
    """Output law of ``qoi`` under the joint input ``law`` through the N-D database ``db``.

    Parameters
    ----------
    db
        A sweep database (`uqdrill.sweep.SweepDatabase`) or any reader with ``space``,
        ``points``, ``derived``, ``t``/``channel`` (or ``quantiles``).
    law
        `JointLaw` over uncertain axes of the database (by axis name).
    qoi
        A scalar QoI name (`uqdrill.uq._nd.SCALAR_QOIS`), a `uqdrill.uq.PooledChannel`, or
        `uqdrill.uq.StickDurations` (the law of a stick phase's duration, with "no stick
        phase" as an atom at 0 s whose probability has its own error in ``info``).
    method
        ``"gp"`` or ``"pce"``: the regressor of scalar QoIs (pooled channels use GPs of their
        principal-component scores; flags use the regime classifier).
    design_point
        ``axis name -> value`` (SI) for every axis not drawn from the law.
    n_draws
        Quadrature nodes of the input law (`uqdrill.uq._quadrature.law_nodes`: equal-
        probability nodes for one uncertain axis, a scrambled Sobol set for several).
    random_state
        Seed of the Sobol set.
    mass_tol, truncate
        Probability outside the database's box above which the law is refused, unless
        ``truncate`` conditions it on the box (reported as ``mass_outside``).

    Returns
    -------
    PropagatedDistribution
        ``info`` holds ``mean``, ``mean_error`` (surrogate + quadrature, one standard error
        each, added in quadrature), ``surrogate_error`` and ``sampling_error`` (the change
        with every other node); for a flag, ``probability`` (the law's mass where the regime
        classifier predicts the flag, `uqdrill.uq._quadrature.regime_probability`) with the
        same errors; for a pooled channel ``cv_ks`` (K-fold KS of one
        conditional law). For `StickDurations`: ``p_no_stick_phase`` and its error, the
        duration classes (``duration_classes``, ``class_edges_s``, ``class_probabilities``)
        and the law's own error (`DurationSurrogate.errors`): ``ks_error`` (the K-fold
        jackknife's standard error of the CDF at its worst point, ``jackknife_cdf_se``),
        ``resolved`` (``ks_error <= RESOLVED_KS``, 0.05), and the K-fold checks
        ``cv_mixture_ks`` and ``cv_ks``.
    """
    if isinstance(n_draws, bool) or not isinstance(n_draws, int) or n_draws < 10:
        raise ValueError(f"n_draws must be an integer >= 10, got {n_draws!r}")
    name = _qoi_name(qoi)
    model = fit_surrogate(db, qoi, method=method)
    points, w, levels, outside = law_points(
        db, law, design_point, n_draws, random_state, mass_tol, truncate
    )
    u = db.space.to_unit(points)
    common: dict[str, Any] = {
        "mass_outside": outside,
        "method": f"nd-{method}" if not name.startswith("pooled:") else "nd-quantile-gp",
        "qoi": name,
    }
    n_nodes = int(points.shape[0])
    if name in FLAG_QOIS:
        p, sur, node = (
            float(v) for v in regime_probability(classifier_latents(model, u), levels, w)
        )
        info = {
            "probability": p,
            "probability_error": math.hypot(sur, node),
            "mean_error": math.hypot(sur, node),
            "surrogate_error": sur,
            "sampling_error": node,
            "cv_misclassification": model.cv_error_,
            "mean": p,
            "n_draws": n_nodes,
        }
        return PropagatedDistribution.from_mixture(
            [], [], [0.0, 1.0], [1 - p, p], unit="1", info=info, **common
        )
    if name == "stick_durations":
        from uqdrill.uq.qoi import NO_STICK_LABEL

        values, wd, p_none = model.law(u)
        err = model.errors(u)
        has = classifier_latents(model.has_clf_, u)
        p_has, sur_has, node_has = regime_probability(has, levels, w)
        info = {
            "p_no_stick_phase": p_none,
            "p_no_stick_phase_error": float(math.hypot(sur_has, node_has)),
            "n_draws": n_nodes,
            "duration_classes": model.n_classes_,
            "class_edges_s": [float(e) for e in model.edges_],
            "class_probabilities": [float(p) for p in model.class_proba(u).mean(axis=0)[1:]],
            **err,
        }
        out = PropagatedDistribution.from_mixture(
            values,
            wd,
            [0.0],
            [p_none],
            atom_labels={0.0: NO_STICK_LABEL},
            unit="s",
            info=info,
            **common,
        )
        out.info["mean"] = float(out.mean)
        return out
    if name.startswith("pooled:"):
        unit = "rad/s" if qoi.name.endswith("speed") else ""

        rows, weights = model.predict(u)  # one block of rows per regime, each over the nodes
        blocks = weights.size // n_nodes

        def pooled(sel: NDArray[np.intp], node_w: NDArray[np.float64]) -> PropagatedDistribution:
            idx = (np.arange(blocks)[:, None] * n_nodes + sel[None, :]).ravel()
            wb = weights[idx] * np.tile(node_w, blocks)
            wr = np.repeat(wb / wb.sum(), rows.shape[1]) / rows.shape[1]
            return PropagatedDistribution.from_mixture(rows[idx].ravel(), wr, unit=unit, **common)

        out = pooled(np.arange(n_nodes), w)
        sl, _, half_w = half_nodes(levels, w)
        half = pooled(np.arange(n_nodes)[sl], half_w)
        y = np.union1d(out.support, half.support)
        node = float(np.max(np.abs(out.cdf(y) - half.cdf(y))))
        sur, mean_sur = model.errors(u, w)
        mean_node = abs(float(out.mean) - float(half.mean))
        out.info.update(
            cv_ks=model.cv_ks_,
            n_draws=n_nodes,
            ks_error=math.hypot(sur, node),
            ks_surrogate_error=sur,
            ks_sampling_error=node,
            mean=float(out.mean),
            mean_error=math.hypot(mean_sur, mean_node),
            surrogate_error=mean_sur,
            sampling_error=mean_node,
        )
        return out
    mean, std = model.predict(u)
    sur = float(np.sqrt(np.mean(std**2)) / math.sqrt(max(1.0, _n_eff(u, db))))
    sur = max(sur, float(model.cv_rmse_) / math.sqrt(max(1.0, _n_eff(u, db))))
    sl, _, half_w = half_nodes(levels, w)
    expectation = float(mean @ w)
    node = abs(expectation - float(mean[sl] @ half_w))
    info = {
        "mean": expectation,
        "mean_error": math.hypot(sur, node),
        "surrogate_error": sur,
        "sampling_error": node,
        "cv_rmse": model.cv_rmse_,
        "n_draws": n_nodes,
    }
    return PropagatedDistribution.from_samples(mean, unit=SCALAR_QOIS[name], info=info, **common)


def _n_eff(u: NDArray[np.float64], db: Any) -> float:
    """Independent surrogate errors over the law's draws: about one per training sample in the
    region the draws cover (errors at draws nearer each other than the samples are shared)."""
    train = db.space.to_unit(db.points)
    lo, hi = u.min(axis=0), u.max(axis=0)
    inside = np.all((train >= lo) & (train <= hi), axis=1)
    return float(max(1, int(inside.sum())))


def sobol(
    db: SweepReader,
    law: JointLaw,
    qoi: str,
    *,
    method: str = "saltelli",
    surrogate: str = "gp",
    design_point: Mapping[str, float] | None = None,
    n: int = 4096,
    random_state: int = 0,
) -> Any:
    """Sobol indices of a scalar ``qoi`` with respect to the law's axes, on the surrogate.

    ``method``: ``"saltelli"`` (SALib's estimators with bootstrap intervals) or ``"pce"`` (from
    a sparse PCE of the surrogate). Flags (P(stick-slip)) use the classifier's probability.
    Returns `uqdrill.uq._sensitivity.SobolIndices` (``law.names`` order).
    """
    from uqdrill.uq._sensitivity import check_sobol_size, sobol_indices

    if _qoi_name(qoi).startswith("pooled:"):
        raise ValueError("Sobol indices need a scalar QoI; use e.g. 'mean_bit_speed'")
    check_sobol_size(n, law.dim, method)  # before the surrogate is fitted
    model = fit_surrogate(db, qoi, method=surrogate)
    space = db.space
    fixed = _check_law(db, law, design_point)
    lo = np.array([space.axis(n).lo for n in law.names])
    hi = np.array([space.axis(n).hi for n in law.names])

    def f(x: NDArray[np.float64]) -> NDArray[np.float64]:
        x = np.clip(x, lo, hi)  # the surrogate is not extrapolated beyond the sweep
        pts = np.empty((x.shape[0], space.dim))
        for j, nm in enumerate(space.names):
            pts[:, j] = fixed[nm] if nm in fixed else x[:, law.names.index(nm)]
        u = space.to_unit(pts)
        if qoi in FLAG_QOIS:
            p: NDArray[np.float64] = model.predict_proba(u)
            return p
        mean: NDArray[np.float64] = model.predict(u)[0]
        return mean

    return sobol_indices(f, law, n=n, method=method, random_state=random_state)
