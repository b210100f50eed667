"""The statistics of the refusal checks (:mod:`.refusals`): kinematic relations and the vertical
force balance of a log, and the common mistakes as corrections.

Everything runs on a uniform grid at the log's median spacing (:func:`grid`: linear
interpolation of the states, the commands held), so timestamp jitter and dropped samples do not
matter.

Kinematic relations (:func:`relations`), in the weak form: the measured rate ``d`` (the
increments of ``x y z`` and of ``phi theta psi`` over each interval, divided by its length)
against the kinematic one ``k`` (the trapezoid over the interval of ``R(phi, theta, psi) [u v w]``
of (1) and ``T(phi, theta) [p q r]`` of (2), :mod:`analysis.gap.plant.frames`), both averaged by the same
Hann window of ``window_s`` (equal for a right log up to the trapezoid's error, however sharp the
motion). Per relation:

* ``energy``: the mean square of ``d - k`` (over the samples where the group moves) at the lag
  (within ``+-max_lag_s``: logging delays between channels) where it is least;
* ``correlation`` and ``slope`` (regression of ``d`` on ``k``) at that lag, over the samples where
  either side exceeds ``strong`` (motion well above the noise), outliers (estimator resets)
  trimmed.

A correction (:class:`Mistake`) negates, swaps or re-expresses columns. Sign flips, swaps and
rotations preserve the norm of the noise, so on a log that is only noise every correction leaves
the energy of a group (x y z, or the angles) unchanged: the ratio of the corrected energy to the
log's is a noise-safe statistic of a mistake.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import convolve1d, maximum_filter1d
from scipy.signal import savgol_filter

from model.actuation import E_X, E_Y
from model.parameters import Parameters

from ..plant.frames import attitude_maps, kinematic_rates

__all__ = ["POSITION", "ATTITUDE", "Relation", "Grid", "Mistake", "AS_LOGGED", "HYPOTHESES", "grid",
           "relation", "relations", "physics"]

POSITION, ATTITUDE = ("x", "y", "z"), ("phi", "theta", "psi")
_COL = {c: i for i, c in enumerate(POSITION + ATTITUDE + ("u", "v", "w", "p", "q", "r"))}
#: Spacing (s) of the decimated grid of the relations (the signals are smoothed over 0.5 s).
RELATION_DT = 0.02


@dataclass
class Grid:
    """A log on a uniform grid: states (angles unwrapped) interpolated, commands held."""

    dt: float
    y: np.ndarray
    cmd: np.ndarray
    window: int
    maps: dict = field(default_factory=dict)

    def attitude(self, y: np.ndarray, key) -> tuple:
        """:func:`attitude_maps` of the corrected states ``y``, computed once per ``key``."""
        if key not in self.maps:
            self.maps[key] = attitude_maps(y[:, 3:6])
        return self.maps[key]

    def weak(self, a: np.ndarray, q: int = 1) -> np.ndarray:
        """``a`` averaged over blocks of ``q`` samples, then by a Hann window of ``window_s``
        (normalised) along axis 0: one test function, sampled every ``q`` samples."""
        n = (len(a) // q) * q
        b = a[:n].reshape(n // q, q, *a.shape[1:]).mean(axis=1)
        w = np.hanning(max(3, self.window // q) + 2)[1:-1]
        return convolve1d(b, w / w.sum(), axis=0, mode="nearest")

    def smooth(self, a: np.ndarray, deriv: int = 0) -> np.ndarray:
        """Savitzky-Golay (quadratic, ``window`` samples) value or derivative along axis 0."""
        return savgol_filter(a, self.window, 2, deriv=deriv, delta=self.dt, axis=0)


def grid(t: np.ndarray, y: np.ndarray, cmd: np.ndarray, window_s: float) -> Grid:
    """The log on a uniform grid at its median spacing, smoothing over ``window_s`` s."""
    dt = float(np.median(np.diff(t)))
    tg = t[0] + dt * np.arange(int(math.floor((t[-1] - t[0]) / dt)) + 1)
    yu = y.copy()
    yu[:, 3:6] = np.unwrap(yu[:, 3:6], axis=0)
    yg = np.column_stack([np.interp(tg, t, yu[:, j]) for j in range(y.shape[1])])
    held = cmd[np.clip(np.searchsorted(t, tg + 1e-9, side="right") - 1, 0, len(t) - 1)]
    return Grid(dt, yg, held, max(5, int(round(window_s / dt)) | 1))


@dataclass
class Relation:
    """One kinematic relation, measured ``d`` against kinematic ``k`` (module docstring).

    Attributes
    ----------
    name : str
        The measured channel (``x`` ... ``psi``).
    correlation, slope : float
        Over the strong samples at the best lag, outliers trimmed (NaN where not tested).
    lag_s : float
        Delay of the measured side behind the kinematic one at that lag (s).
    strong_s : float
        Time where either side is strong (s).
    tested : bool
        At least ``min_strong_s`` of strong time.
    energy : float
        Least mean square of ``d - k`` over the lags (all samples).
    """

    name: str
    correlation: float
    slope: float
    lag_s: float
    strong_s: float
    tested: bool
    energy: float

    def stats(self) -> dict:
        return {"correlation": self.correlation, "slope": self.slope, "lag_s": self.lag_s,
                "strong_s": self.strong_s, "tested": self.tested, "energy": self.energy}


def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """``a . b`` without BLAS (whose threads, on a loaded machine, make a 1-D dot 100 times slower)."""
    return float(np.einsum("i,i->", a, b))


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    return _dot(a, b) / math.sqrt(max(_dot(a, a) * _dot(b, b), 1e-300))


def relation(name: str, d: np.ndarray, k: np.ndarray, dt: float, strong: float, st,
             moving: np.ndarray | None = None) -> Relation:
    """The statistics of ``d`` against ``k`` (uniform grid of spacing ``dt``; ``st`` the
    :class:`~.refusals.Refusals`): see the module docstring. The energy is averaged over the
    samples ``moving`` (default all)."""
    L = int(round(st.max_lag_s / dt))
    n = len(d)
    d, k = np.ascontiguousarray(d, dtype=float), np.ascontiguousarray(k, dtype=float)  # fast dots
    m = np.ones(n) if moving is None else moving.astype(float)
    mk, mkk, dd2 = m * k, m * k * k, d * d

    def span(lag):  # the samples of d and of k compared at this lag
        return slice(max(lag, 0), n + min(lag, 0)), slice(max(-lag, 0), n - max(lag, 0))

    energies = []
    for lag in range(-L, L + 1):
        a, b = span(lag)
        energies.append((_dot(dd2[a], m[b]) - 2.0 * _dot(d[a], mk[b]) + mkk[b].sum()) / max(m[b].sum(), 1.0))
    lag = int(np.argmin(energies)) - L
    a, b = span(lag)
    dd, kk = d[a], k[b]
    sel = (np.abs(kk) > strong) | (np.abs(dd) > strong)
    energy = max(float(energies[lag + L]), 0.0)
    if sel.sum() * dt < st.min_strong_s:
        return Relation(name, math.nan, math.nan, lag * dt, float(sel.sum() * dt), False, energy)
    x, y = dd[sel], kk[sel]
    s = float(_dot(x, y) / max(_dot(y, y), 1e-300))
    r = x - s * y  # trim outliers (estimator resets, glitches) and refit
    scale = 1.4826 * float(np.median(np.abs(r - np.median(r))))
    keep = np.abs(r) <= 6.0 * scale + 0.1 * strong
    if keep.sum() >= 0.9 * len(r):
        x, y = x[keep], y[keep]
        s = float(_dot(x, y) / max(_dot(y, y), 1e-300))
    return Relation(name, _corr(x, y), s, lag * dt, float(len(x) * dt), True, energy)


@dataclass(frozen=True)
class Mistake:
    """A common mistake, as the correction that undoes it (see :data:`HYPOTHESES`).

    Attributes
    ----------
    name : str
    looks : str
        What the log looks like (the start of the refusal message).
    fix : str
        What the CSV needs.
    negate : tuple of str
        Columns negated.
    swap_xy : bool
        ``x`` and ``y`` swapped.
    heading_from_east : bool
        ``psi -> pi/2 - psi`` (a heading from east, anticlockwise).
    earth_velocity : bool
        ``u v w`` taken as earth-frame velocities: ``d/dt [x y z] = [u v w]``.
    """

    name: str
    looks: str
    fix: str
    negate: tuple = ()
    swap_xy: bool = False
    heading_from_east: bool = False
    earth_velocity: bool = False

    def correct(self, y: np.ndarray) -> np.ndarray:
        """The states ``y`` (N, 12, angles unwrapped or not) with the correction applied."""
        out = y.copy()
        for c in self.negate:
            out[:, _COL[c]] = -out[:, _COL[c]]
        if self.swap_xy:
            out[:, [0, 1]] = out[:, [1, 0]]
        if self.heading_from_east:
            out[:, 5] = math.pi / 2 - out[:, 5]
        return out

    def correct_rates(self, d: np.ndarray) -> np.ndarray:
        """The measured rates ``d/dt [x y z phi theta psi]`` (N, 6) of the corrected states."""
        out = d.copy()
        for c in self.negate:
            if _COL[c] < 6:
                out[:, _COL[c]] = -out[:, _COL[c]]
        if self.swap_xy:
            out[:, [0, 1]] = out[:, [1, 0]]
        if self.heading_from_east:
            out[:, 5] = -out[:, 5]
        return out

    @property
    def attitude_key(self) -> tuple:
        """What the correction does to the Euler angles (equal keys: equal ``R`` and ``T``)."""
        return (self.heading_from_east,) + tuple(c for c in self.negate if c in ATTITUDE)


AS_LOGGED = Mistake("as_logged", "", "")
_NED = "the CSV needs NED depth, z > 0 under water"
#: Corrections tried, simplest first (a later one is named only if it fits clearly better).
HYPOTHESES = (
    Mistake("altitude", "z looks up-positive (an altitude)", _NED, ("z",)),
    Mistake("heave", "w looks up-positive (or the body axes are forward-left-up)", "the CSV needs the "
            "body-frame w, positive down (FRD)", ("w",)),
    Mistake("altitude_climb", "z and w look up-positive (an altitude and a climb rate: they agree with each "
            "other, not with gravity)", _NED + ", and w positive down (or z = 0 is not the water surface)",
            ("z", "w")),
    Mistake("enu", "x y z look like East-North-Up", "the CSV needs North-East-Down: x north, y east, z down, "
            "psi from north", ("z",), True, True),
    Mistake("enu_position", "x y z look like East-North-Up", "the CSV needs North-East-Down: x north, y east, "
            "z down", ("z",), True),
    Mistake("swap_xy", "x and y look swapped", "the CSV needs x north, y east", (), True),
    Mistake("flu", "the body axes look like forward-left-up (FLU)", "the CSV needs forward-right-down body "
            "axes (negate v w q r, and theta psi)", ("v", "w", "q", "r", "theta", "psi")),
    Mistake("flu_body", "u v w and p q r look like forward-left-up (FLU) body axes", "the CSV needs "
            "forward-right-down body axes (negate v w q r)", ("v", "w", "q", "r")),
    Mistake("flu_velocity", "u v w look like forward-left-up (FLU) body axes", "the CSV needs "
            "forward-right-down body velocities (negate v and w)", ("v", "w")),
    Mistake("flu_rates", "p q r look like forward-left-up (FLU) body axes", "the CSV needs "
            "forward-right-down body rates (negate q and r)", ("q", "r")),
    Mistake("earth_velocity", "u v w look like earth-frame (NED) velocities", "the CSV needs body-frame "
            "velocities, u v w = R^T [vN vE vD]", earth_velocity=True),
)


def relations(g: Grid, st, mistake: Mistake = AS_LOGGED) -> list:
    """The six relations (x y z, then phi theta psi) of the log on ``g`` with ``mistake``
    corrected."""
    y = mistake.correct(g.y)
    Rv, Tw = kinematic_rates(y, maps=g.attitude(y, mistake.attitude_key))
    k = np.column_stack([y[:, 6:9] if mistake.earth_velocity else Rv, Tw])
    # the weak form: the increments over each interval against the trapezoid of the rates, both
    # averaged by one test function (a derivative of noisy samples smoothed alike on both sides);
    # the measured side is linear in the corrections: averaged once
    q = max(1, int(round(RELATION_DT / g.dt)))  # smoothed over window_s: a coarser grid keeps everything
    if "d" not in g.maps:
        g.maps["d"] = g.weak(np.diff(g.y[:, 0:6], axis=0) / g.dt, q)
    d = mistake.correct_rates(g.maps["d"])
    k, dt = g.weak(0.5 * (k[:-1] + k[1:]), q), g.dt * q
    if "moving" not in g.maps:
        g.maps["moving"] = [_moving(d[:, s], k[:, s], dt, thr, st)
                            for s, thr in ((slice(0, 3), st.strong_velocity), (slice(3, 6), st.strong_rate))]
    mp, ma = g.maps["moving"]
    return ([relation(POSITION[j], d[:, j], k[:, j], dt, st.strong_velocity, st, mp) for j in range(3)]
            + [relation(ATTITUDE[j], d[:, 3 + j], k[:, 3 + j], dt, st.strong_rate, st, ma) for j in range(3)])


def _moving(d: np.ndarray, k: np.ndarray, dt: float, strong: float, st) -> np.ndarray | None:
    """Samples where the vector of measured or of kinematic rates exceeds ``strong`` (their norms
    are the same under every correction), widened by the lags; None (all samples) if they last
    under ``min_moving_s``."""
    m = (np.linalg.norm(d, axis=1) > strong) | (np.linalg.norm(k, axis=1) > strong)
    m = maximum_filter1d(m.astype(np.uint8), 2 * int(round(st.max_lag_s / dt)) + 1).astype(bool)
    return m if m.sum() * dt >= st.min_moving_s else None


# --- gravity and thrust --------------------------------------------------------------------------

def _inner(mask: np.ndarray, guard: int) -> np.ndarray:
    """Samples of ``mask`` whose whole neighbourhood of ``guard`` samples is in ``mask``."""
    return ~maximum_filter1d((~mask).astype(np.uint8), 2 * guard + 1, mode="nearest").astype(bool)


def _held(flag: np.ndarray, n: int) -> np.ndarray:
    """True where ``flag`` held at this and the ``n`` samples before."""
    c = np.concatenate([[0], np.cumsum(~flag)])
    i = np.arange(len(flag))
    return (c[i + 1] - c[np.maximum(i - n, 0)]) == 0


def physics(g: Grid, P: Parameters, st, surface_z: float, mistake: Mistake = AS_LOGGED) -> dict:
    """The statistics of ``air_idle``, ``air_thrust`` and ``water_thrust`` (None: not applicable).

    Air is ``z < surface_z - air_margin``, water ``z > surface_z + z_delta + air_margin`` (the
    smoothed depth), each at least ``settle_s`` from the other samples. The upward thrust of the
    commanded speeds is ``-K_0T (R sum_i u_i t_i)_z`` with ``t_i`` of (9)-(13); motors are idle
    where it stays below ``idle m g`` for ``idle_hold_s``; a vehicle idle and still (mean speed
    over ``rest_s`` below ``strong_velocity``) is standing on a deck and is left out.
    """
    y = mistake.correct(g.y)
    cmd, dt = g.cmd, g.dt
    z = g.smooth(y[:, 2]) - surface_z
    zdd = g.smooth(y[:, 2], deriv=2)
    pos = g.smooth(y[:, 0:3])
    h = max(1, int(round(st.rest_s / (2 * dt))))
    ahead, behind = np.minimum(np.arange(len(pos)) + h, len(pos) - 1), np.maximum(np.arange(len(pos)) - h, 0)
    speed = np.linalg.norm(pos[ahead] - pos[behind], axis=1) / (2 * h * dt)  # mean speed over rest_s
    u = cmd[:, :4] * np.abs(cmd[:, :4])
    sb, cb = np.sin(cmd[:, 4]), np.cos(cmd[:, 4])
    f_body = np.column_stack([cb * (u @ np.array(E_X, float)) / math.sqrt(2.0),
                              cb * (u @ np.array(E_Y, float)) / math.sqrt(2.0), -sb * u.sum(axis=1)])
    G, grav = P["m"] * P["g"], P["g"]
    f_air = -P["K_0T"] * kinematic_rates(y, f_body, g.attitude(y, mistake.attitude_key))[0][:, 2]
    guard = int(round(st.settle_s / dt))
    air = _inner(z < -st.air_margin, guard)
    water = _inner(z > P["z_delta"] + st.air_margin, guard)
    idle = _held(f_air < st.idle * G, int(round(st.idle_hold_s / dt)))
    rest = idle & (speed < st.strong_velocity)
    out = {"air_s": float(air.sum() * dt), "water_s": float(water.sum() * dt)}
    sel = air & idle & ~rest
    out["air_idle"] = None if sel.sum() * dt < st.min_check_s else {
        "fall_g": float(zdd[sel].mean() / grav), "idle_s": float(sel.sum() * dt),
        "thrust_mg": float(np.median(f_air[sel]) / G)}
    sel = air & ~rest
    need = P["m"] * (grav - zdd[sel])
    out["air_thrust"] = None if (sel.sum() * dt < st.min_check_s or need.sum() < 0.1 * G * sel.sum()) else {
        "ratio": float(f_air[sel].sum() / need.sum()), "air_s": float(sel.sum() * dt),
        "median_omega": float(np.median(np.abs(cmd[sel, :4])))}
    thrust = P["K_1T"] * (cmd[:, :4] ** 2).sum(axis=1)
    out["water_thrust"] = None if water.sum() * dt < st.min_check_s else {
        "median_mg": float(np.median(thrust[water]) / G), "water_s": float(water.sum() * dt),
        "median_omega": float(np.median(np.abs(cmd[water, :4])))}
    return out
