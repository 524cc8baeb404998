"""One conformance suite for the seams of `uqdrill._types`, as scikit-learn's estimator checks.

Every reader of a sweep database (a full and a compact N-D store, a version-1 file, the shipped
``data/paper_sweep.h5``, `uqdrill.uq.SyntheticSweep` and the analytic stand-ins of the UQ and
map tests) goes through the same checks of the reader protocols, and `uqdrill.uq.propagate`
answers on each; every surrogate of `uqdrill.uq._nd` and `uqdrill.uq._durations_nd` goes through
the same estimator checks. The databases are small (16-32 samples of the stand-in solver).
"""

from __future__ import annotations

import inspect
import math
import pickle
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from maps._map_standin import SPACE as MAP_SPACE
from maps._map_standin import StandInMap
from scipy import stats
from sweep._standin import NDStandin, nd_space, standin_params, standin_result
from sweep._v1_writer import write_v1
from uq._nd_standin import SPACE as ND_SPACE
from uq._nd_standin import StandInND

from uqdrill import _types
from uqdrill._data import default_database_path
from uqdrill.space import qmc
from uqdrill.sweep import SweepDatabase, run_sweep
from uqdrill.uq import (
    PAPER_MEAN,
    PAPER_VARIANCE,
    JointLaw,
    SyntheticSweep,
    lognormal_from_moments,
    propagate,
)
from uqdrill.uq._durations_nd import DurationSurrogate
from uqdrill.uq._nd import QuantileSurrogate, RegimeClassifier, ScalarSurrogate
from uqdrill.uq.qoi import PooledChannel, ScalarDerived, StickDurations

PARAMS = standin_params()
RPM = 2 * math.pi / 60
#: Derived quantities a reader may hold (``DESIGN.md``); flags are bool.
DERIVED = (
    "ssi",
    "stick_fraction",
    "stick_slip",
    "sustained_stick_slip",
    "n_stick_phases",
    "mean_stick_duration",
    "window",
)
FLAGS = ("stick_slip", "sustained_stick_slip")


# --- the readers ---------------------------------------------------------------------------------


def _nd_store(path, store: str) -> SweepDatabase:
    if not path.exists():
        space = nd_space()
        points = qmc(space, 32, seed=2)
        kwargs = {"n_quantiles": 51} if store == "compact" else {}
        run_sweep(
            PARAMS,
            space,
            points,
            path,
            executor="serial",
            progress=False,
            simulate=NDStandin(),
            store=store,
            **kwargs,
        )
    return SweepDatabase(path)


def _v1_file(path) -> SweepDatabase:
    if not path.exists():
        a1 = np.linspace(1e-3, 8e-3, 12)
        write_v1(path, PARAMS, [(a, standin_result(PARAMS, a)) for a in a1[::-1]])
    return SweepDatabase(path)


def _shipped() -> SweepDatabase:
    path = default_database_path()
    if not path.exists():
        pytest.skip(f"no {path}")
    return SweepDatabase(path)


def _paper_law() -> Any:
    return lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)


ND_LAW = JointLaw({"a1": stats.lognorm(s=0.25, scale=3.3e-3), "wob": stats.uniform(9e4, 2e4)})


@dataclass(frozen=True)
class Reader:
    """How to open one reader (``open(tmp_dir)``, twice for a second read), which protocol it
    keeps, and the law `propagate` is asked about on it."""

    open: Callable[[Any], Any]
    protocol: type
    law: Callable[[], Any]
    design_point: dict[str, float] = field(default_factory=dict)
    #: a store sorts its points lexicographically; the stand-ins keep their design's order
    sorted_points: bool = True


READERS = {
    "full N-D store": Reader(
        lambda d: _nd_store(d / "full.h5", "full"), _types.FullSweepReader, lambda: ND_LAW
    ),
    "compact N-D store": Reader(
        lambda d: _nd_store(d / "compact.h5", "compact"),
        _types.CompactSweepReader,
        lambda: ND_LAW,
    ),
    "version-1 file": Reader(lambda d: _v1_file(d / "v1.h5"), _types.FullSweepReader, _paper_law),
    "shipped paper sweep": Reader(lambda d: _shipped(), _types.FullSweepReader, _paper_law),
    "SyntheticSweep": Reader(
        lambda d: SyntheticSweep(np.linspace(1e-3, 9e-3, 20)), _types.FullSweepReader, _paper_law
    ),
    "N-D stand-in of the UQ tests": Reader(
        lambda d: StandInND(qmc(ND_SPACE, 32, seed=1)),
        _types.FullSweepReader,
        lambda: ND_LAW,
        sorted_points=False,
    ),
    "map stand-in": Reader(
        lambda d: StandInMap(qmc(MAP_SPACE, 32, seed=1)),
        _types.CompactSweepReader,
        lambda: {"a1": stats.lognorm(s=0.25, scale=3.3e-3)},
        design_point={"wob": 1e5, "omega_target": 100 * RPM},
        sorted_points=False,
    ),
}


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("conformance")


@pytest.fixture(scope="module")
def open_reader(data_dir):
    """``open_reader(name)``: the reader ``name`` of `READERS`, opened once per module."""
    opened: dict[str, Any] = {}

    def get(name: str) -> Any:
        if name not in opened:
            opened[name] = READERS[name].open(data_dir)
        return opened[name]

    return get


@pytest.fixture(scope="module", params=list(READERS), ids=list(READERS))
def reader(request, open_reader):
    return READERS[request.param], open_reader(request.param)


#: Fitting the pooled law's surrogate on an N-D reader takes seconds: those cases are slow.
_ND = ("full N-D store", "compact N-D store", "N-D stand-in of the UQ tests", "map stand-in")
PROPAGATE_CASES = [
    pytest.param(
        name,
        qoi,
        id=f"{name}-{qoi}",
        marks=[pytest.mark.slow] if qoi == "bit_speed" and name in _ND else [],
    )
    for name in READERS
    for qoi in ("stick_slip", "bit_speed")
]


def _arrays(db: Any) -> dict[str, Any]:
    """Everything a reader holds per sample, by the protocols it keeps."""
    out: dict[str, Any] = {"points": db.points, "a1": db.a1, "t": db.t}
    for name in DERIVED:
        try:
            out[f"derived/{name}"] = db.derived(name)
        except KeyError:
            pass
    if isinstance(db, _types.StickReader):
        out["stick_durations"] = db.stick_durations
    if isinstance(db, _types.FullSweepReader):
        out.update({f"channel/{name}": db.channel(name) for name in db.channels})
    if isinstance(db, _types.CompactSweepReader) and db.quantile_levels.size:
        out["quantile_levels"] = db.quantile_levels
        out["quantiles/bit_speed"] = db.quantiles("bit_speed")
    return out


# --- the reader checks ---------------------------------------------------------------------------


def test_every_reader_keeps_its_protocol(reader):
    spec, db = reader
    assert isinstance(db, _types.SweepReader)
    assert isinstance(db, spec.protocol)
    assert isinstance(db.space, _types.ParameterSpaceLike)
    assert all(isinstance(axis, _types.AxisLike) for axis in db.space.axes)


def test_points_a1_and_length_agree_and_lie_in_the_space(reader):
    spec, db = reader
    n = len(db)
    points = db.points
    assert n > 0 and points.shape == (n, db.space.dim) and points.dtype == np.float64
    np.testing.assert_array_equal(db.space.check_points(points), points)
    assert db.a1.shape == (n,) and db.a1.dtype == np.float64
    if "a1" in db.space.names:
        np.testing.assert_array_equal(db.a1, points[:, db.space.index("a1")])
    if db.space.dim == 1:
        assert np.all(np.diff(points[:, 0]) > 0), "a one-axis reader's points ascend"
    elif spec.sorted_points:
        np.testing.assert_array_equal(np.lexsort(points.T[::-1]), np.arange(n))


def test_derived_quantities_have_one_row_per_sample_and_flags_are_bool(reader):
    _, db = reader
    n = len(db)
    held = []
    for name in DERIVED:
        try:
            values = np.asarray(db.derived(name))
        except KeyError:
            continue
        held.append(name)
        assert values.shape == ((n, 2) if name == "window" else (n,)), name
        if name in FLAGS:
            assert values.dtype == np.bool_, name
    assert {"ssi", "stick_slip"} <= set(held)
    with pytest.raises(KeyError):
        db.derived("no_such_quantity")


def test_time_series_and_stick_phases_have_one_row_per_sample(reader):
    _, db = reader
    n = len(db)
    t = db.t
    assert t.ndim == 1 and t.size > 1 and np.all(np.diff(t) > 0) and t.dtype == np.float64
    if isinstance(db, _types.StickReader):
        durations = db.stick_durations
        assert len(durations) == n
        assert all(d.ndim == 1 and np.all(d > 0) for d in durations)
        censored = getattr(db, "stick_censored", None)
        if censored is not None:
            assert [c.shape for c in censored] == [d.shape for d in durations]
            assert all(c.dtype == np.bool_ for c in censored)
    if not isinstance(db, _types.FullSweepReader) or not db.channels:
        pytest.skip("no time series")
    for name in db.channels:
        values = db.channel(name)
        assert values.shape[:2] == (n, t.size), name
        assert np.all(np.isfinite(values)), name
    with pytest.raises(KeyError):
        db.channel("no_such_channel")


def test_quantiles_have_one_non_decreasing_row_per_sample(reader):
    _, db = reader
    if not isinstance(db, _types.CompactSweepReader) or not db.quantile_levels.size:
        pytest.skip("no quantiles")
    levels = db.quantile_levels
    assert levels.ndim == 1 and levels[0] >= 0 and levels[-1] <= 1
    assert np.all(np.diff(levels) > 0)
    q = db.quantiles("bit_speed")
    assert q.shape == (len(db), levels.size)
    assert np.all(np.diff(q, axis=1) >= 0)
    with pytest.raises(KeyError):
        db.quantiles("no_such_channel")


def test_a_reader_read_twice_gives_identical_arrays(reader, data_dir):
    spec, db = reader
    first, again, other = _arrays(db), _arrays(db), _arrays(spec.open(data_dir))
    for second in (again, other):
        assert first.keys() == second.keys()
        for key, value in first.items():
            if isinstance(value, list):
                assert len(value) == len(second[key])
                for x, y in zip(value, second[key], strict=True):
                    np.testing.assert_array_equal(x, y, err_msg=key)
            else:
                np.testing.assert_array_equal(value, second[key], err_msg=key)
                assert np.asarray(value).dtype == np.asarray(second[key]).dtype, key


@pytest.mark.parametrize(("name", "qoi"), PROPAGATE_CASES)
def test_propagate_answers_on_every_reader_with_its_stated_error(open_reader, name, qoi):
    spec, db = READERS[name], open_reader(name)
    out = propagate(
        db,
        spec.law(),
        qoi,
        design_point=spec.design_point or None,
        truncate=True,
        n_draws=1000,
    )
    info = out.info
    assert math.isfinite(info["mean"])
    if qoi == "stick_slip":
        assert 0.0 <= info["probability"] <= 1.0
        assert info["probability_error"] >= 0
        assert info["probability"] == info["mean"]
    assert info["mean_error"] >= 0  # one standard error, every method (ERROR_CONVENTION)


def test_a_one_axis_stand_in_answers_through_the_surrogate_methods_too():
    # SyntheticSweep had no `channels`: the surrogate methods took it for a compact store and
    # asked it for quantiles (AttributeError)
    db = READERS["SyntheticSweep"].open(None)
    out = propagate(db, _paper_law(), "bit_speed", method="gp", truncate=True, n_draws=500)
    speeds = db.channel("bit_speed")
    assert speeds.min() <= out.info["mean"] <= speeds.max()
    assert out.info["ks_error"] >= 0


def test_the_qois_read_every_full_reader_they_apply_to(reader):
    _, db = reader
    if not isinstance(db, _types.FullSweepReader) or "bit_speed" not in db.channels:
        pytest.skip("no bit-speed channel")
    for qoi in (PooledChannel("bit_speed"), StickDurations(), ScalarDerived("ssi")):
        assert isinstance(qoi, _types.QoI)
        laws = qoi.conditional(db)
        assert laws.n == len(db)
        np.testing.assert_array_equal(laws.a1, db.a1)


# --- the surrogate checks ------------------------------------------------------------------------


def _training():
    """Unit points, the stick-slip flag, the SSI, the pooled bit speed's quantile rows and the
    stick durations of 48 samples of the N-D stand-in."""
    db = StandInND(qmc(ND_SPACE, 48, seed=5, kind="lhs"))
    u = ND_SPACE.to_unit(db.points)
    flag = db.derived("stick_slip")
    t0, t1 = db.derived("window")[0]
    inside = (db.t >= t0) & (db.t <= t1)
    levels = (np.arange(20) + 0.5) / 20
    rows = np.quantile(db.channel("bit_speed")[:, inside], levels, axis=1).T
    return u, flag, db.derived("ssi"), rows, db.stick_durations


U, FLAG, SSI, ROWS, DURATIONS = _training()
U_NEW = np.random.default_rng(11).random((25, 2))


@dataclass(frozen=True)
class Kind:
    """One surrogate: its class and settings, how to fit it, ask it, and the cross-validation
    error it states."""

    cls: type
    args: dict[str, Any]
    fit: Callable[..., Any]
    predict: Callable[[Any, np.ndarray], tuple[np.ndarray, ...]]
    shapes: Callable[[np.ndarray], tuple[tuple[int, ...] | None, ...]]
    cv_error: Callable[[Any], float]
    protocol: type

    def make(self, **extra: Any) -> Any:
        return self.cls(**{**self.args, **extra})


def _duration_predict(model, u):
    values, weights, p_none = model.law(u)
    return values, weights, np.array([p_none])


SURROGATES = {
    "RegimeClassifier": Kind(
        RegimeClassifier,
        {},
        lambda m, **kw: m.fit(U, FLAG, **kw),
        lambda m, u: (m.predict(u), m.predict_proba(u), *m.latent(u)),
        lambda u: ((len(u),),) * 4,
        lambda m: m.cv_error_,
        _types.RegimeModel,
    ),
    "ScalarSurrogate gp": Kind(
        ScalarSurrogate,
        {"method": "gp"},
        lambda m, **kw: m.fit(U, SSI, FLAG, **kw),
        lambda m, u: m.predict(u),
        lambda u: ((len(u),),) * 2,
        lambda m: m.cv_rmse_,
        _types.ScalarModel,
    ),
    "ScalarSurrogate pce": Kind(
        ScalarSurrogate,
        {"method": "pce", "pce_order": 3},
        lambda m, **kw: m.fit(U, SSI, FLAG, **kw),
        lambda m, u: m.predict(u),
        lambda u: ((len(u),),) * 2,
        lambda m: m.cv_rmse_,
        _types.ScalarModel,
    ),
    "QuantileSurrogate": Kind(
        QuantileSurrogate,
        {},
        lambda m, **kw: m.fit(U, ROWS, FLAG, **kw),
        lambda m, u: m.predict(u),
        lambda u: ((2 * len(u), ROWS.shape[1]), (2 * len(u),)),
        lambda m: m.cv_ks_,
        _types.QuantileModel,
    ),
    "DurationSurrogate": Kind(
        DurationSurrogate,
        {"min_class": 4},
        lambda m, **kw: m.fit(U, DURATIONS, **kw),
        _duration_predict,
        lambda u: (None, None, (1,)),
        lambda m: m.errors(U_NEW)["cv_ks"],
        _types.DurationModel,
    ),
}


@pytest.fixture(scope="module", params=list(SURROGATES), ids=list(SURROGATES))
def fitted(request):
    kind = SURROGATES[request.param]
    model = kind.make()
    return kind, model, kind.fit(model)


def _settings(cls: type) -> dict[str, Any]:
    sig = inspect.signature(cls.__init__)
    return {n: p.default for n, p in sig.parameters.items() if n != "self"}


@pytest.mark.parametrize("name", list(SURROGATES))
def test_init_stores_its_settings_and_learns_nothing(name):
    kind = SURROGATES[name]
    model = kind.make(random_state=7)
    settings = _settings(kind.cls)
    assert vars(model).keys() == settings.keys()
    given = {**settings, **kind.args, "random_state": 7}
    for key, value in given.items():
        assert getattr(model, key) is value or getattr(model, key) == value, key
    assert not [a for a in vars(model) if a.endswith("_")]
    assert isinstance(model, _types.Surrogate)


def test_fit_returns_the_estimator_and_leaves_its_settings_alone(fitted):
    kind, model, out = fitted
    assert out is model
    settings = _settings(type(model))
    assert {k: getattr(model, k) for k in settings} == {
        k: getattr(kind.make(), k) for k in settings
    }
    learned = set(vars(model)) - set(settings)
    assert learned and all(a.endswith("_") for a in learned), sorted(learned)
    assert isinstance(model, kind.protocol)


def test_predictions_have_their_shapes_and_are_finite(fitted):
    kind, model, _ = fitted
    out = kind.predict(model, U_NEW)
    for value, shape in zip(out, kind.shapes(U_NEW), strict=True):
        if shape is not None:
            assert value.shape == shape
        assert np.all(np.isfinite(value))


def test_the_stated_cross_validation_error_is_a_non_negative_number(fitted):
    kind, model, _ = fitted
    error = kind.cv_error(model)
    assert isinstance(error, float) and error >= 0
    if isinstance(model, _types.RegimeModel):
        assert model.probability_error(U_NEW) >= 0
    if isinstance(model, _types.QuantileModel):
        assert model.law_error(U_NEW) >= 0
    if isinstance(model, _types.DurationModel):
        assert model.errors(U_NEW)["ks_error"] >= 0


def test_fitting_twice_with_the_same_seed_gives_the_same_predictions(fitted):
    kind, model, _ = fitted
    # the predictions do not depend on the error estimate (K-fold refits), which is skipped
    again = kind.fit(kind.make(), estimate_error=False)
    for x, y in zip(kind.predict(model, U_NEW), kind.predict(again, U_NEW), strict=True):
        np.testing.assert_array_equal(x, y)


#: Every implementation assigned to its protocol, for the type checker (which, unlike
#: ``isinstance``, compares the signatures too); the last line is the control it must reject.
STATIC = """\
from uqdrill import _types as T
from uqdrill.space import Axis, ParameterSpace
from uqdrill.sweep import SweepDatabase
from uqdrill.uq import EmpiricalLaw, JointLaw, SyntheticSweep
from uqdrill.uq._durations_nd import DurationSurrogate
from uqdrill.uq._nd import QuantileSurrogate, RegimeClassifier, ScalarSurrogate
from uqdrill.uq.qoi import PooledChannel, QuantityOfInterest, ScalarDerived, StickDurations


def conforming(
    db: SweepDatabase, synthetic: SyntheticSweep, space: ParameterSpace, axis: Axis
) -> None:
    full: T.ParamsReader = db
    compact: T.CompactSweepReader = db
    also_full: T.ParamsReader = synthetic
    space_like: T.ParameterSpaceLike = space
    axis_like: T.AxisLike = axis
    joint: T.JointLawLike = JointLaw({"a1": EmpiricalLaw.from_samples([1.0, 2, 3, 4, 5])})
    law: T.Law = EmpiricalLaw.from_samples([1.0, 2, 3, 4, 5])
    qois: list[QuantityOfInterest] = [PooledChannel(), StickDurations(), ScalarDerived("ssi")]
    regime: T.RegimeModel = RegimeClassifier()
    scalar: T.ScalarModel = ScalarSurrogate()
    quantile: T.QuantileModel = QuantileSurrogate()
    duration: T.DurationModel = DurationSurrogate()


def control(synthetic: SyntheticSweep) -> None:
    wrong: T.CompactSweepReader = synthetic
"""


@pytest.mark.slow
def test_the_type_checker_finds_every_implementation_true_to_its_protocol(tmp_path):
    api = pytest.importorskip("mypy.api")
    path = tmp_path / "static_conformance.py"
    path.write_text(STATIC)
    root = Path(__file__).resolve().parents[1]
    args = [str(path), "--config-file", str(root / "pyproject.toml"), "--no-incremental"]
    out, _, _ = api.run([*args, "--cache-dir", str(tmp_path / "cache")])
    errors = [line for line in out.splitlines() if ": error:" in line]
    control = STATIC.splitlines().index("    wrong: T.CompactSweepReader = synthetic") + 1
    assert len(errors) == 1 and errors[0].startswith(f"{path}:{control}:"), out


def test_a_fitted_surrogate_pickles_to_the_same_predictions(fitted):
    kind, model, _ = fitted
    back = pickle.loads(pickle.dumps(model))
    assert type(back) is type(model)
    for x, y in zip(kind.predict(model, U_NEW), kind.predict(back, U_NEW), strict=True):
        np.testing.assert_array_equal(x, y)
