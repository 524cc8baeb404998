"""The measurement-noise model and the Gaussian likelihood of summary statistics."""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqdrill.calibrate._record import RecordError, _registry
from uqdrill.calibrate._stats import STATISTICS, SummaryStatistics
from uqdrill.calibrate._surrogate import SummarySurrogate

__all__ = ["GaussianSummaryLikelihood", "NoiseModel", "parse_noise"]

#: Channel whose white noise enters each standard-deviation statistic.
_WHITE_OF = {"torque_std": "top_torque", "speed_std": "top_speed"}
_GROUPS = {
    "torque": ("torque_mean", "torque_std"),
    "speed": ("speed_mean", "speed_std"),
    "period": ("period",),
}


@dataclass(frozen=True)
class NoiseModel:
    """Measurement noise of the summary statistics (standard deviations, SI units).

    The variance of statistic ``s`` is ``(relative[s] * |observed s|)^2 + absolute[s]^2``,
    to which the likelihood adds the record-length error and the surrogate's error. A sensor's
    white noise (``white_sd[channel]``, per sample) is not added as a variance but to the
    *predicted* standard deviations, ``sqrt(pred^2 + white^2)``, since it raises them.

    The default: torque statistics 5 % (a top-drive torque from the motor current is rarely
    better), speed statistics 1 %, period 10 %, with floors of 50 N m, 0.01 rad/s and 0.5 s.
    """

    relative: Mapping[str, float] = field(
        default_factory=lambda: {
            "torque_mean": 0.05,
            "torque_std": 0.05,
            "speed_mean": 0.01,
            "speed_std": 0.01,
            "period": 0.10,
        }
    )
    absolute: Mapping[str, float] = field(
        default_factory=lambda: {
            "torque_mean": 50.0,
            "torque_std": 50.0,
            "speed_mean": 0.01,
            "speed_std": 0.01,
            "period": 0.5,
        }
    )
    white_sd: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for what, table in (("relative", self.relative), ("absolute", self.absolute)):
            for name, value in table.items():
                if name not in STATISTICS:
                    raise ValueError(f"noise {what}: unknown statistic {name!r}")
                if not (math.isfinite(value) and value >= 0.0):
                    raise ValueError(f"noise {what} {name}={value!r} must be >= 0")
        for ch, value in self.white_sd.items():
            if ch not in ("top_torque", "top_speed"):
                raise ValueError(f"white noise of unknown channel {ch!r}")
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"white noise of {ch} = {value!r} must be >= 0")

    def sd(self, names: Sequence[str], observed: ArrayLike) -> NDArray[np.float64]:
        """Noise standard deviation of the statistics ``names`` at ``observed (k,)``."""
        y = np.abs(np.asarray(observed, dtype=float))
        rel = np.array([self.relative.get(n, 0.0) for n in names])
        ab = np.array([self.absolute.get(n, 0.0) for n in names])
        return np.sqrt((rel * y) ** 2 + ab**2)

    def as_dict(self) -> dict[str, dict[str, float]]:
        return {
            "relative": dict(self.relative),
            "absolute": dict(self.absolute),
            "white_sd": dict(self.white_sd),
        }


_ITEM = re.compile(r"^\s*(white_)?([a-z_]+)\s*=\s*(.+?)\s*$")


def parse_noise(items: Iterable[str], base: NoiseModel | None = None) -> NoiseModel:
    """A :class:`NoiseModel` from ``NAME=VALUE`` texts, on top of ``base`` (default model).

    ``NAME`` is a statistic (``torque_mean``), a group (``torque``, ``speed``, ``period``: all
    its statistics) or ``white_torque`` / ``white_speed`` (sensor white noise per sample).
    ``VALUE`` is a percentage (``5%``: relative), a quantity (``200 N m``, ``2 rpm``: absolute
    in the statistic's unit), a plain number (absolute, SI), or both joined by ``+``
    (``3%+100 N m``). A percentage replaces the relative part only, a quantity the absolute
    part only.
    """
    base = base or NoiseModel()
    rel, ab, white = dict(base.relative), dict(base.absolute), dict(base.white_sd)
    for item in items:
        m = _ITEM.match(item)
        if m is None:
            raise ValueError(
                f"cannot read the noise {item!r}; write NAME=VALUE, e.g. torque=5% or "
                "torque_std=200 N m or white_torque=100 N m"
            )
        is_white, name, text = bool(m.group(1)), m.group(2), m.group(3)
        if is_white:
            channel = {"torque": "top_torque", "speed": "top_speed"}.get(name)
            if channel is None:
                raise ValueError(f"noise {item!r}: white noise is white_torque or white_speed")
            unit = "N*m" if name == "torque" else "rad/s"
            white[channel] = _absolute(text, unit, item)
            continue
        names = _GROUPS.get(name, (name,) if name in STATISTICS else ())
        if not names:
            raise ValueError(
                f"noise {item!r}: unknown statistic {name!r}; use one of "
                f"{[*STATISTICS, *_GROUPS, 'white_torque', 'white_speed']}"
            )
        for part in text.split("+"):
            part = part.strip()
            if part.endswith("%"):
                try:
                    value = float(part[:-1]) / 100.0
                except ValueError:
                    raise ValueError(f"noise {item!r}: {part!r} is not a percentage") from None
                if not (math.isfinite(value) and value >= 0.0):
                    raise ValueError(f"noise {item!r}: a percentage must be >= 0")
                for n in names:
                    rel[n] = value
            else:
                for n in names:
                    ab[n] = _absolute(part, STATISTICS[n][0], item)
    return NoiseModel(rel, ab, white)


def _absolute(text: str, unit: str, item: str) -> float:
    try:
        value = float(text)
    except ValueError:
        try:
            q = _registry().Quantity(text)
            value = float(q.to(unit).magnitude)
        except Exception:
            raise ValueError(
                f"noise {item!r}: cannot read {text!r} as a quantity in {unit}"
            ) from None
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"noise {item!r}: a standard deviation must be >= 0")
    return value


class GaussianSummaryLikelihood:
    """Gaussian likelihood of observed summary statistics under a summary surrogate.

    ``log L(theta) = sum_s log N(y_s; mu_s(theta), noise_s^2 + record_s^2 + surr_s(theta)^2)``
    plus, when the record states whether a downhole tool saw stick-slip, ``log(1 -
    flag_error)`` where the surrogate predicts that regime and ``log(flag_error)`` where not
    (the statistics jump at the stick-slip threshold, and the flag says on which side the
    record lies).

    Parameters
    ----------
    surrogate : summary surrogate
        See :mod:`uqdrill.calibrate._surrogate` (``predict``, ``regime``, ``names``).
    observed : SummaryStatistics
    noise : NoiseModel
    names : sequence of str, optional
        Statistics to use (default: all of the surrogate's).
    flag_error : float
        Probability that the downhole stick-slip flag is wrong.
    """

    def __init__(
        self,
        surrogate: SummarySurrogate,
        observed: SummaryStatistics,
        noise: NoiseModel,
        *,
        names: Sequence[str] | None = None,
        flag_error: float = 0.02,
    ) -> None:
        self.surrogate = surrogate
        self.names = tuple(surrogate.names if names is None else names)
        unknown = [n for n in self.names if n not in surrogate.names]
        if unknown:
            raise ValueError(f"the surrogate does not predict {unknown}")
        self.index = np.array([surrogate.names.index(n) for n in self.names])
        self.y, self.record_sd = observed.vector(self.names)
        self.noise_sd = noise.sd(self.names, self.y)
        self.fixed_var = self.noise_sd**2 + self.record_sd**2
        if np.any(self.fixed_var <= 0.0):
            zero = [n for n, v in zip(self.names, self.fixed_var, strict=True) if v <= 0.0]
            raise RecordError(
                f"statistics {zero} have zero noise; give them a noise (e.g. --noise {zero[0]}=1%)"
            )
        white = {**noise.white_sd, **observed.white_sd}
        self.white = np.array([white.get(_WHITE_OF.get(n, ""), 0.0) for n in self.names])
        self.stick_slip = observed.stick_slip
        if not 0.0 < flag_error < 0.5:
            raise ValueError(f"flag_error={flag_error!r} must lie in (0, 0.5)")
        self.flag_error = flag_error

    def _as_recorded(
        self, mu: NDArray[np.float64], surr: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Predicted statistics ``(m, k)`` as the record shows them (white noise added to the
        standard deviations) and their total sd."""
        if np.any(self.white > 0.0):
            noisy = np.sqrt(mu**2 + self.white**2)
            with np.errstate(invalid="ignore", divide="ignore"):
                slope = np.where(noisy > 0.0, np.abs(mu) / noisy, 1.0)
            mu = np.where(self.white > 0.0, noisy, mu)
            surr = np.where(self.white > 0.0, surr * slope, surr)
        return mu, np.sqrt(self.fixed_var + surr**2)

    def _regimes(
        self, theta: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Log weights ``(2, m)`` and per-regime ``(2, m, k)`` means and total sds, for a
        surrogate with ``predict_regimes`` (row 0 without, row 1 with stick-slip). The
        weights include the downhole flag when the record has one."""
        sur: Any = self.surrogate
        p, mean, std = sur.predict_regimes(theta)
        mu = np.empty((2, mean.shape[1], self.index.size))
        sd = np.empty_like(mu)
        for g in (0, 1):
            mu[g], sd[g] = self._as_recorded(mean[g][:, self.index], std[g][:, self.index])
        with np.errstate(divide="ignore"):
            logw = np.log(np.vstack([1.0 - p, p]))
        if self.stick_slip is not None:
            flag = np.array([math.log(self.flag_error), math.log1p(-self.flag_error)])
            logw = logw + (flag[::-1] if not self.stick_slip else flag)[:, None]
        return logw, mu, sd

    def predicted(self, theta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Predicted statistics as the record would show them, and their total sd, ``(m, k)``.

        For a regime-split surrogate: the moments of the mixture weighted by the regime
        probability (and the downhole flag)."""
        if hasattr(self.surrogate, "predict_regimes"):
            logw, mu, sd = self._regimes(theta)
            w = np.exp(logw - np.logaddexp(logw[0], logw[1]))[:, :, None]
            mean = np.sum(w * mu, axis=0)
            var = np.sum(w * (sd**2 + mu**2), axis=0) - mean**2
            return mean, np.sqrt(np.maximum(var, 0.0))
        mu, surr = self.surrogate.predict(theta)
        return self._as_recorded(mu[:, self.index], surr[:, self.index])

    def _gauss(self, mu: NDArray[np.float64], sd: NDArray[np.float64]) -> NDArray[np.float64]:
        return -0.5 * np.sum(((self.y - mu) / sd) ** 2 + np.log(2.0 * np.pi * sd**2), axis=-1)

    def chi2(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Sum of squared standardised residuals at ``theta (m, d)``: ``(m,)`` (for a
        regime-split surrogate, in the regime that explains the record better there)."""
        if hasattr(self.surrogate, "predict_regimes"):
            logw, mu, sd = self._regimes(theta)
            chi = np.sum(((self.y - mu) / sd) ** 2, axis=-1)
            better = np.argmax(logw + self._gauss(mu, sd), axis=0)
            return chi[better, np.arange(chi.shape[1])]
        mu, sd = self.predicted(theta)
        return np.sum(((self.y - mu) / sd) ** 2, axis=1)

    def __call__(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Log-likelihood at ``theta (m, d)``: ``(m,)`` (``-inf`` where undefined).

        With a regime-split surrogate (``predict_regimes``) it is the mixture
        ``log((1 - p) L_0 + p L_1)`` of the two regimes' Gaussian likelihoods, ``p`` the
        probability of stick-slip (times the downhole flag's probability when given)."""
        if hasattr(self.surrogate, "predict_regimes"):
            logw, mu, sd = self._regimes(theta)
            out = np.logaddexp(*(logw + self._gauss(mu, sd)))
            return np.where(np.isfinite(out), out, -np.inf)
        mu, sd = self.predicted(theta)
        out = self._gauss(mu, sd)
        if self.stick_slip is not None:
            same = self.surrogate.regime(theta) == self.stick_slip
            out = out + np.where(same, math.log1p(-self.flag_error), math.log(self.flag_error))
        return np.where(np.isfinite(out), out, -np.inf)
