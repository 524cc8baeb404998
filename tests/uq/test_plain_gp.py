"""A fitted Gaussian process as plain arrays (`uqdrill.uq._plaingp`): scikit-learn's numbers
bit for bit, on every kernel shape the package fits, and a cached surrogate read back
without importing scikit-learn."""

from __future__ import annotations

import copy
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, Matern, WhiteKernel

from uqdrill.uq._nd import QuantileSurrogate, RegimeClassifier, ScalarSurrogate, _gp_kernel
from uqdrill.uq._plaingp import KernelRef, PlainGP, as_sklearn_kernel, plain_gp, plainify

pytestmark = pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")


def _data(n=60, d=3, seed=0):
    rng = np.random.default_rng(seed)
    u = rng.random((n, d))
    y = np.sin(4 * u[:, 0]) + u[:, 1] ** 2 - 0.5 * u[:, 2] + 0.01 * rng.standard_normal(n)
    return u, y, rng.random((500, d))


KERNELS = {
    "matern52_white (uq surrogates)": lambda d: _gp_kernel(d),
    "matern15": lambda d: ConstantKernel(2.0) * Matern(np.full(d, 0.4), nu=1.5),
    "matern05_white": lambda d: ConstantKernel(1.0) * Matern(0.3, nu=0.5) + WhiteKernel(1e-4),
    "rbf (1-D propagator)": lambda d: ConstantKernel(1.0) * RBF(np.full(d, 0.5)),
    "matern_inf": lambda d: Matern(0.5, nu=np.inf) + WhiteKernel(1e-3),
}


@pytest.mark.parametrize("normalize", [True, False])
@pytest.mark.parametrize("name", sorted(KERNELS))
def test_plain_gp_predicts_scikit_learns_numbers_exactly(name, normalize):
    u, y, q = _data()
    gp = GaussianProcessRegressor(KERNELS[name](u.shape[1]), normalize_y=normalize).fit(u, y)
    plain = plain_gp(gp)
    assert isinstance(plain, PlainGP)
    mean, std = gp.predict(q, return_std=True)
    pm, ps = plain.predict(q, return_std=True)
    np.testing.assert_array_equal(pm, mean)
    np.testing.assert_array_equal(ps, std)
    np.testing.assert_array_equal(plain.predict(q[:7]), gp.predict(q[:7]))
    assert plain.kernel_ == gp.kernel_  # rebuilt from the same floats
    again = pickle.loads(pickle.dumps(plain))
    np.testing.assert_array_equal(again.predict(q, return_std=True)[1], std)


def test_a_refit_on_the_rebuilt_kernel_is_the_same_fit():
    u, y, q = _data(seed=3)
    gp = GaussianProcessRegressor(_gp_kernel(3), normalize_y=True).fit(u, y)
    ref = plainify({"k": gp.kernel_})["k"]
    assert isinstance(ref, KernelRef)
    a = GaussianProcessRegressor(gp.kernel_, normalize_y=True, optimizer=None).fit(u[:40], y[:40])
    b = GaussianProcessRegressor(as_sklearn_kernel(ref), normalize_y=True, optimizer=None).fit(
        u[:40], y[:40]
    )
    np.testing.assert_array_equal(a.alpha_, b.alpha_)
    np.testing.assert_array_equal(a.predict(q), b.predict(q))


def _surrogates():
    u, y, q = _data(n=80, seed=5)
    flag = u[:, 0] + 0.3 * u[:, 1] > 0.6
    clf = RegimeClassifier(0).fit(u, flag)
    scalar = ScalarSurrogate("gp").fit(u, y, flag, classifier=clf)
    rows = np.sort(y[:, None] + 0.1 * np.linspace(-1, 1, 20)[None, :], axis=1)
    rows[flag, :4] = 0.0  # an atom
    quant = QuantileSurrogate(0).fit(u, rows, flag, classifier=clf)
    return clf, scalar, quant, q


def _answers(clf, scalar, quant, q):
    return [
        *clf.latent(q),
        np.array([clf.probability_error(q)]),
        *scalar.predict(q),
        *quant.predict(q),
        np.array(quant.errors(q)),
    ]


def test_plainified_surrogates_give_the_same_numbers_as_the_fitted_ones():
    fresh = _surrogates()
    plain = plainify(copy.deepcopy(list(fresh[:3])))
    for a, b in zip(_answers(*fresh), _answers(*plain, fresh[3]), strict=True):
        np.testing.assert_array_equal(a, b)
    payload = pickle.dumps(plain)
    assert b"sklearn" not in payload  # no estimator, no kernel object left
    assert isinstance(plain[0].model_, PlainGP)
    assert all(isinstance(m, PlainGP) for m in plain[0].fold_models_)


def test_a_plain_surrogate_is_read_back_and_evaluated_without_scikit_learn(tmp_path):
    clf, scalar, quant, q = _surrogates()
    expect = scalar.predict(q)
    path = tmp_path / "s.pkl"
    path.write_bytes(pickle.dumps(plainify(copy.deepcopy(scalar))))
    np.save(tmp_path / "q.npy", q)
    code = textwrap.dedent(
        f"""
        import pickle, sys
        import numpy as np
        s = pickle.loads(open({str(path)!r}, "rb").read())
        m, sd = s.predict(np.load({str(tmp_path / "q.npy")!r}))
        np.save({str(tmp_path / "m.npy")!r}, np.stack([m, sd]))
        print(sorted(k for k in sys.modules if k.startswith(("sklearn", "scipy.stats"))))
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    got = np.load(tmp_path / "m.npy")
    np.testing.assert_array_equal(got[0], expect[0])
    np.testing.assert_array_equal(got[1], expect[1])
