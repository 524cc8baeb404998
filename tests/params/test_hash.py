"""The parameter hash identifies the model: cost budgets are not part of it."""

from __future__ import annotations

from pathlib import Path

import h5py

from uqdrill.params import DATABASE_NUMERICS, paper_parameters, params_hash
from uqdrill.sweep import SweepDatabase

SHIPPED = Path(__file__).resolve().parents[2] / "data" / "paper_sweep.h5"


def test_budgets_do_not_change_the_hash_but_model_values_do():
    p = paper_parameters()
    assert params_hash(p.replace(numerics={"max_steps": 5000, "max_wall_time": 60.0})) == (
        params_hash(p)
    )
    assert params_hash(p.with_a1(1e-3)) != params_hash(p)
    assert params_hash(p.replace(numerics={"dt_max": 5e-3})) != params_hash(p)


def test_the_shipped_database_keeps_its_identity():
    """A database written before the budget fields existed still matches its own parameters
    (the paper set with DATABASE_NUMERICS), so it can be resumed and extended with them (the
    sweep command's default for an existing database). The defaults' numerics are no longer
    the database's, so the paper set with today's defaults is a different set: a sweep of it
    starts a new database instead of mixing samples of two numerics."""
    with h5py.File(SHIPPED, "r") as f:
        stored = str(f.attrs["params_hash"])
    assert stored == params_hash(paper_parameters().replace(numerics=DATABASE_NUMERICS))
    assert stored == params_hash(SweepDatabase(SHIPPED).params)
    assert stored != params_hash(paper_parameters())
