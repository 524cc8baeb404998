from __future__ import annotations

import pytest

from uqdrill._data import default_database_path


@pytest.fixture(scope="session")
def shipped_db():
    path = default_database_path()
    if not path.exists():
        pytest.skip(f"no {path}")
    from uqdrill.sweep import SweepDatabase

    return SweepDatabase(path)
