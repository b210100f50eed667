"""Distributions of the swept values, parsed from a spec's TOML tables.

A value in a spec is either a number (fixed) or a table with a ``dist`` key::

    m    = 0.72                                                  # fixed
    K_0T = { dist = "uniform", low = 1.0e-6, high = 1.2e-6 }
    Z_w  = { dist = "normal", mean = 10.26, std = 0.5 }           # mean defaults to the nominal
    X_u  = { dist = "normal", rel_std = 0.1, low = 5.0 }          # std = 10 % of the mean, truncated
    B    = { dist = "lognormal", median = 7.03, sigma = 0.02 }    # median * exp(sigma Z)
    psi_start = { dist = "choice", values = [0.0, 1.5708], weights = [3, 1] }
    z_start   = { dist = "grid", low = -1.5, high = -0.5, n = 5 } # or values = [...]

Every random draw maps one uniform number ``u`` through the inverse CDF, and ``u`` is kept in
``[U_MIN, 1 - U_MIN]`` (``U_MIN = 2**-54``): a normal never goes beyond ``Z_MAX = 8.3`` standard
deviations of its mean, so the range a distribution can draw (:meth:`Distribution.extremes`) is
finite and exact, and a spec is checked against the parameters' domains before any run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from scipy.special import ndtr, ndtri

from .errors import SpecError

__all__ = [
    "U_MIN",
    "Z_MAX",
    "Distribution",
    "Fixed",
    "Uniform",
    "Normal",
    "LogNormal",
    "Choice",
    "Grid",
    "parse_distribution",
    "uniform_draw",
    "describe",
    "check_extremes",
]

U_MIN = 2.0**-54
#: The largest |Z| a normal draw can reach (the inverse normal CDF at U_MIN).
Z_MAX = float(-ndtri(U_MIN))


def uniform_draw(rng: np.random.Generator) -> float:
    """One uniform number in ``[U_MIN, 1 - U_MIN]`` (53 random bits, never 0 or 1)."""
    return (int(rng.integers(0, 2**53)) + 0.5) * 2.0**-53


@dataclass(frozen=True)
class Distribution:
    """Base class: ``value(u)`` maps a uniform draw to a value; ``extremes()`` bounds it."""

    random = True  # False for fixed values and grids (no draw)

    def value(self, u: float) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def extremes(self) -> tuple[float, ...]:  # pragma: no cover - abstract
        """Values that bound everything the distribution can produce (each attainable or a limit)."""
        raise NotImplementedError

    def canonical(self) -> dict:
        """A JSON-able description (for the spec hash and the report)."""
        out = {"dist": type(self).__name__.lower()}
        for k, v in self.__dict__.items():
            if isinstance(v, float) and not math.isfinite(v):
                continue  # an open end (an untruncated normal)
            out[k] = list(v) if isinstance(v, tuple) else v
        return out


@dataclass(frozen=True)
class Fixed(Distribution):
    """A fixed value."""

    constant: float
    random = False

    def value(self, u: float = 0.5) -> float:
        return self.constant

    def extremes(self):
        return (self.constant,)

    def canonical(self) -> dict:
        return {"dist": "fixed", "value": self.constant}


@dataclass(frozen=True)
class Uniform(Distribution):
    """Uniform on ``[low, high]``."""

    low: float
    high: float

    def value(self, u: float) -> float:
        return self.low + u * (self.high - self.low)

    def extremes(self):
        return (self.low, self.high)


@dataclass(frozen=True)
class Normal(Distribution):
    """Normal ``N(mean, std^2)``, optionally truncated to ``[low, high]`` (inverse-CDF sampling)."""

    mean: float
    std: float
    low: float = -math.inf
    high: float = math.inf

    def _cdf_range(self) -> tuple[float, float]:
        return float(ndtr((self.low - self.mean) / self.std)), float(ndtr((self.high - self.mean) / self.std))

    def value(self, u: float) -> float:
        a, b = self._cdf_range()
        z = float(ndtri(a + u * (b - a)))
        z = min(max(z, -Z_MAX), Z_MAX)
        return min(max(self.mean + self.std * z, self.low), self.high)

    def extremes(self):
        return (max(self.low, self.mean - Z_MAX * self.std), min(self.high, self.mean + Z_MAX * self.std))


@dataclass(frozen=True)
class LogNormal(Distribution):
    """``median * exp(sigma Z)``: a multiplicative uncertainty; keeps the sign of ``median``."""

    median: float
    sigma: float

    def value(self, u: float) -> float:
        return self.median * math.exp(self.sigma * float(ndtri(u)))

    def extremes(self):
        return (self.median * math.exp(-Z_MAX * self.sigma), self.median * math.exp(Z_MAX * self.sigma))


@dataclass(frozen=True)
class Choice(Distribution):
    """One of ``values``, with probabilities proportional to ``weights`` (default equal)."""

    values: tuple[float, ...]
    weights: tuple[float, ...]

    def value(self, u: float) -> float:
        cum = np.cumsum(self.weights)
        i = int(np.searchsorted(cum, u * cum[-1], side="right"))
        return self.values[min(i, len(self.values) - 1)]

    def extremes(self):
        return self.values


@dataclass(frozen=True)
class Grid(Distribution):
    """A grid axis: runs go through the cartesian product of all grid axes, in spec order."""

    values: tuple[float, ...]
    random = False

    def value(self, u: float) -> float:  # a grid value is chosen by the run index, not drawn
        raise TypeError("a grid value is chosen by the run index: use Grid.values")

    def extremes(self):
        return self.values


_KEYS = {
    "fixed": {"value"},
    "uniform": {"low", "high"},
    "normal": {"mean", "std", "rel_std", "low", "high"},
    "lognormal": {"median", "sigma"},
    "choice": {"values", "weights"},
    "grid": {"values", "low", "high", "n"},
}


def _number(where: str, key: str, raw: Any) -> float:
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise SpecError(f"{where}: {key!r} must be a number but got {raw!r}")
    v = float(raw)
    if not math.isfinite(v):
        raise SpecError(f"{where}: {key!r} must be finite but got {v}")
    return v


def _numbers(where: str, key: str, raw: Any) -> tuple[float, ...]:
    if not isinstance(raw, (list, tuple)) or not raw:
        raise SpecError(f"{where}: {key!r} must be a non-empty list of numbers but got {raw!r}")
    return tuple(_number(where, f"{key}[{i}]", x) for i, x in enumerate(raw))


def parse_distribution(raw: Any, where: str, nominal: float | None = None) -> Distribution:
    """A :class:`Distribution` from a spec value (a number or a table with ``dist``).

    Parameters
    ----------
    raw : number or mapping
        The TOML value.
    where : str
        Its path in the spec, for error messages (``"parameters.m"``).
    nominal : float, optional
        The default of ``mean`` (normal) and ``median`` (lognormal).

    Raises
    ------
    SpecError
        Naming ``where`` and what is wrong.
    """
    if not isinstance(raw, Mapping):
        return Fixed(_number(where, "value", raw))
    kind = raw.get("dist")
    if kind not in _KEYS:
        raise SpecError(f"{where}: 'dist' must be one of {', '.join(sorted(_KEYS))} but got {kind!r}")
    unknown = sorted(set(raw) - _KEYS[kind] - {"dist"})
    if unknown:
        raise SpecError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))} for a {kind} distribution "
                        f"(expected: {', '.join(sorted(_KEYS[kind]))})")
    get = {k: raw[k] for k in raw if k != "dist"}
    if kind == "fixed":
        if "value" not in get:
            raise SpecError(f"{where}: a fixed distribution needs 'value'")
        return Fixed(_number(where, "value", get["value"]))
    if kind == "uniform":
        missing = {"low", "high"} - set(get)
        if missing:
            raise SpecError(f"{where}: a uniform distribution needs {', '.join(sorted(missing))}")
        lo, hi = _number(where, "low", get["low"]), _number(where, "high", get["high"])
        if not lo < hi:
            raise SpecError(f"{where}: a uniform distribution needs low < high but got low = {lo}, high = {hi}")
        return Uniform(lo, hi)
    if kind == "normal":
        return _normal(get, where, nominal)
    if kind == "lognormal":
        median = _number(where, "median", get["median"]) if "median" in get else nominal
        if median is None or median == 0.0:
            raise SpecError(f"{where}: a lognormal distribution needs a non-zero 'median' (no nominal value to default to)"
                            if median is None else f"{where}: a lognormal distribution needs a non-zero 'median'; "
                            f"the nominal is 0: give 'median' or use a normal or uniform distribution")
        if "sigma" not in get:
            raise SpecError(f"{where}: a lognormal distribution needs 'sigma' (the standard deviation of log|value|)")
        sigma = _number(where, "sigma", get["sigma"])
        if sigma <= 0.0:
            raise SpecError(f"{where}: a lognormal distribution needs sigma > 0 but got {sigma}")
        return LogNormal(median, sigma)
    if kind == "choice":
        if "values" not in get:
            raise SpecError(f"{where}: a choice distribution needs 'values'")
        values = _numbers(where, "values", get["values"])
        weights = _numbers(where, "weights", get["weights"]) if "weights" in get else (1.0,) * len(values)
        if len(weights) != len(values):
            raise SpecError(f"{where}: 'weights' must have one entry per value: expected {len(values)} but got {len(weights)}")
        if min(weights) < 0.0 or sum(weights) <= 0.0:
            raise SpecError(f"{where}: 'weights' must be >= 0 with a positive sum but got {list(weights)}")
        return Choice(values, weights)
    return _grid(get, where)


def _normal(get: Mapping[str, Any], where: str, nominal: float | None) -> Normal:
    mean = _number(where, "mean", get["mean"]) if "mean" in get else nominal
    if mean is None:
        raise SpecError(f"{where}: a normal distribution needs 'mean' (no nominal value to default to)")
    if ("std" in get) == ("rel_std" in get):
        raise SpecError(f"{where}: a normal distribution needs exactly one of 'std' and 'rel_std'")
    if "std" in get:
        std = _number(where, "std", get["std"])
    else:
        std = _number(where, "rel_std", get["rel_std"]) * abs(mean)
    if std <= 0.0:
        raise SpecError(f"{where}: a normal distribution needs a standard deviation > 0 but got {std}"
                        + (" (rel_std of a zero mean)" if "rel_std" in get and mean == 0.0 else ""))
    lo = _number(where, "low", get["low"]) if "low" in get else -math.inf
    hi = _number(where, "high", get["high"]) if "high" in get else math.inf
    if not lo < hi:
        raise SpecError(f"{where}: a truncated normal needs low < high but got low = {lo}, high = {hi}")
    d = Normal(mean, std, lo, hi)
    a, b = d._cdf_range()
    if b - a < 1e-12:
        raise SpecError(f"{where}: the truncation [{lo}, {hi}] leaves no probability mass of N({mean}, {std}^2)")
    return d


def _grid(get: Mapping[str, Any], where: str) -> Grid:
    if "values" in get:
        if {"low", "high", "n"} & set(get):
            raise SpecError(f"{where}: a grid takes either 'values' or 'low', 'high' and 'n', not both")
        values = _numbers(where, "values", get["values"])
    else:
        missing = {"low", "high", "n"} - set(get)
        if missing:
            raise SpecError(f"{where}: a grid needs 'values', or 'low', 'high' and 'n' (missing {', '.join(sorted(missing))})")
        lo, hi = _number(where, "low", get["low"]), _number(where, "high", get["high"])
        n = get["n"]
        if isinstance(n, bool) or not isinstance(n, int) or n < 2:
            raise SpecError(f"{where}: a grid's 'n' must be an integer >= 2 but got {n!r}")
        if not lo < hi:
            raise SpecError(f"{where}: a grid needs low < high but got low = {lo}, high = {hi}")
        values = tuple(float(v) for v in np.linspace(lo, hi, n))
    if len(set(values)) != len(values):
        raise SpecError(f"{where}: a grid's values must be distinct but got {list(values)}")
    return Grid(values)


def describe(d: Distribution) -> str:
    """A short human-readable description (for the report)."""
    if isinstance(d, Fixed):
        return f"{d.constant:g}"
    if isinstance(d, Uniform):
        return f"U({d.low:g}, {d.high:g})"
    if isinstance(d, Normal):
        trunc = "" if (math.isinf(d.low) and math.isinf(d.high)) else f" on [{d.low:g}, {d.high:g}]"
        return f"N({d.mean:g}, {d.std:g}^2){trunc}"
    if isinstance(d, LogNormal):
        return f"{d.median:g} exp({d.sigma:g} Z)"
    if isinstance(d, Choice):
        return "one of " + ", ".join(f"{v:g}" for v in d.values)
    if isinstance(d, Grid):
        return "grid " + ", ".join(f"{v:g}" for v in d.values)
    return repr(d)


def check_extremes(d: Distribution, where: str, check, what: str) -> None:
    """Raise :class:`SpecError` if ``check(v)`` (an error text or None) fails at an extreme of ``d``.

    Parameters
    ----------
    d : Distribution
    where : str
        Spec path, for the message.
    check : callable
        ``check(value) -> str | None``: the problem with that value, or None.
    what : str
        What the values are (``"'m'"``), for the message.
    """
    for v in d.extremes():
        problem = check(v)
        if problem:
            how = "is" if isinstance(d, Fixed) else f"({describe(d)}) can draw"
            raise SpecError(f"{where}: the value {how} {v:g}, which {what} cannot take: {problem}"
                            + ("" if isinstance(d, (Fixed, Choice, Grid)) else
                               "; narrow or truncate the distribution (low/high) or use a lognormal"))
