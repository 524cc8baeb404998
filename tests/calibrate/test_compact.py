"""Statistics of a compact store (channel quantiles, no time series) for the calibration."""

from __future__ import annotations

import numpy as np
import pytest

from uqdrill.calibrate import DEFAULT_STATISTICS, database_window
from uqdrill.calibrate._stats import database_statistics


class CompactStandIn:
    """A compact-store reader: quantiles of top_torque/top_speed over the analysis window."""

    store = "compact"
    quantile_levels = np.linspace(0.0, 1.0, 201)
    t = np.arange(0.0, 100.05, 0.1)

    class params:  # noqa: N801 - stands in for DrillStringParams
        class analysis:  # noqa: N801
            analysis_start = 20.0

    def __init__(self):
        tt = self.t[self.t >= 20.0]
        self.points = np.array([[1.0], [2.0], [3.0]])
        self.series = {
            "top_torque": [4000 + 900 * k * np.sin(2 * np.pi * tt / 4.3) for k in (1, 2, 3)],
            "top_speed": [10 + 0.5 * k * np.sign(np.sin(2 * np.pi * tt / 7.0)) for k in (1, 2, 3)],
        }

    def quantiles(self, name):
        return np.array([np.quantile(x, self.quantile_levels) for x in self.series[name]])


def test_moments_from_the_quantile_function_match_the_time_series():
    db = CompactStandIn()
    got = database_statistics(db, DEFAULT_STATISTICS)
    for i in range(3):
        torque, speed = db.series["top_torque"][i], db.series["top_speed"][i]
        want = [torque.mean(), torque.std(), speed.mean(), speed.std()]
        np.testing.assert_allclose(got[i], want, rtol=2e-3)
    assert database_window(db, 10.0) == (20.0, pytest.approx(100.0))  # always the whole window
    with pytest.raises(ValueError, match="period"):
        database_statistics(db, ("torque_mean", "period"))
