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


def test_a_stored_text_from_before_rho_inf_lateral_keeps_its_meaning_and_its_hash():
    """Before numerics.rho_inf_lateral existed, numerics.rho_inf applied to every component.
    A stored canonical text without the field is read (stored=True) with the lateral value
    equal to its rho_inf, and hashes like the same set written today; read as a user file
    (stored=False), a missing key takes today's default."""
    from uqdrill.params import from_toml_string, to_toml_string
    from uqdrill.params._toml import text_hash

    old = paper_parameters().replace(numerics={"rho_inf": 0.8, "rho_inf_lateral": 0.8})
    lines = to_toml_string(old).splitlines()
    legacy = "\n".join(line for line in lines if not line.startswith("rho_inf_lateral")) + "\n"
    assert "rho_inf_lateral" not in legacy and "rho_inf = 0.8" in legacy
    assert from_toml_string(legacy, stored=True).numerics.rho_inf_lateral == 0.8
    assert from_toml_string(legacy).numerics.rho_inf_lateral == 0.6
    assert text_hash(legacy) == params_hash(old)
    split = old.replace(numerics={"rho_inf_lateral": 0.6})
    assert params_hash(split) != params_hash(old)
