"""The log made ready for the residuals: smoothed states, the media and the intervals to trust.

:func:`prepare` smooths the logged states (Savitzky-Golay; the depth shorter and linear, so a
water entry's sharp deceleration is followed without lag), derives the medium of every sample
from the smoothed depth by (15) with its hysteresis (or takes the log's ``medium`` column), and
marks the intervals the residuals may use: not a medium switch, not a depth too close to a
medium boundary to tell the medium from its noise (:func:`_ambiguous`), not the band where
plausible switching laws disagree (:func:`switching_ambiguous`, trusted or not by
:mod:`~analysis.gap.evidence.switching`), not just after a plunge (:func:`_fast_entries`). The
result, :class:`Prepared`, also evaluates the plant on the log (:meth:`Prepared.increments`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.ndimage import correlate1d
from scipy.signal import savgol_filter

from model.effects import delayed_commands
from model.parameters import Parameters

from ..errors import MediumError
from ..log.flightlog import FlightLog
from ..plant.engine import Engine, euler_to_quat_np, plant_states
from ..plant.inputs import ACTUATOR_PARAMS, motor_speeds, servo_tilt
from ..plant.media import derive_medium
from .noise import kinematic_sigma

__all__ = ["Z_WINDOW", "Z_ORDER", "SURFACE_ZONE", "SWITCH_MARGIN", "INPUT_PARAMS", "Prepared", "prepare",
           "switching_ambiguous"]

#: Smoothing of the depth (s, polynomial order) for the medium and the crossing times.
Z_WINDOW, Z_ORDER = 0.31, 3
#: Half width of the surface zone (m) around the transition band [0, z_delta]: the where map
#: counts the samples within it as ``transition``.
SURFACE_ZONE = 0.1


def _sg_window(dt: float, seconds: float) -> int:
    n = max(5, int(round(seconds / dt)))
    return n if n % 2 else n + 1


@dataclass(frozen=True)
class Prepared:
    """A log made ready for the residuals (arrays by sample or by interval), and the plant
    evaluated on it: :meth:`increments` (the model's velocity increments, a candidate's or the
    nominal ones), :meth:`actual_inputs`, :meth:`medium_for`, :meth:`smooth` (the weak form).

    Attributes
    ----------
    log : FlightLog
    t : ndarray (N,)
    h : ndarray (N - 1,)
        Interval lengths (s).
    y, y_smooth : ndarray (N, 12)
        Logged and smoothed (Savitzky-Golay, 0.21 s, quadratic) states.
    cmd : ndarray (N, 5)
    medium : ndarray (N,) of int
        Model medium (0 air, 1 transition, 2 water): the log's column or derived from depth.
    zone : ndarray (N,) of int
        The where map's medium: transition within :data:`SURFACE_ZONE` of the surface band.
    valid : ndarray (N - 1,) of bool
        Intervals used in the residuals.
    sigma : ndarray (12,)
        Sensor noise of the state columns.
    kernel : ndarray
        The test function ``w``.
    dnu : ndarray (N - 1, 6)
        Logged velocity increments.
    params : Parameters
        The nominal parameters.
    untrusted : ndarray (N,) of bool
        Samples whose medium the data cannot tell (noise, plausible switching laws) or just
        after a plunge: no model can be checked there (the intervals around them are not
        ``valid``; a re-simulation stops at them).
    band : ndarray (N,) of bool
        Samples untrusted only because plausible switching laws disagree there
        (:func:`switching_ambiguous`).
    band_trusted : tuple
        ``(valid, untrusted)`` as they would be with the band trusted (:meth:`trusting_band`).
    plunge : ndarray (N,) of bool
        Samples untrusted because they follow a plunge (propellers entering the water at air
        speeds): a re-simulation that crosses the surface still stops there.
    media : dict
        Medium sequences of other switching depths, ``(z_delta, z_hyst) -> (N,)``
        (:meth:`medium_for`), filled on demand.
    inputs : dict
        The actual inputs of the plants evaluated so far (:meth:`actual_inputs`), by the values
        of :data:`INPUT_PARAMS`, filled on demand.
    shared : dict
        What depends on the logged states ``y`` alone (:attr:`base_states`), filled on demand and
        shared with the copies of :meth:`trusting_band` and :meth:`with_commands`.
    """

    log: FlightLog
    t: np.ndarray
    h: np.ndarray
    y: np.ndarray
    y_smooth: np.ndarray
    cmd: np.ndarray
    medium: np.ndarray
    zone: np.ndarray
    valid: np.ndarray
    sigma: np.ndarray
    kernel: np.ndarray
    dnu: np.ndarray
    params: Parameters
    untrusted: np.ndarray | None = None
    band: np.ndarray | None = None
    band_trusted: tuple | None = field(default=None, repr=False)
    media: dict = field(default_factory=dict, repr=False)
    plunge: np.ndarray | None = None
    inputs: dict = field(default_factory=dict, repr=False, compare=False)
    shared: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n(self) -> int:
        return len(self.t)

    @property
    def t_mid(self) -> np.ndarray:
        """Centre of each interval (s)."""
        return 0.5 * (self.t[:-1] + self.t[1:])

    def medium_for(self, P) -> np.ndarray:
        """The medium sequence of a model whose switching depths (``z_delta``, ``z_hyst``) may
        differ from the nominal ones (a ``surface_switching`` candidate): derived again from the
        smoothed depth with its own (15), unless the log gives the medium."""
        same = P["z_delta"] == self.params["z_delta"] and P["z_hyst"] == self.params["z_hyst"]
        if same or "medium" in self.log.extra:
            return self.medium
        key = (float(P["z_delta"]), float(P["z_hyst"]))
        if key not in self.media:
            self.media[key] = derive_medium(self.y_smooth[:, 2], P, start=int(self.medium[0]))
        return self.media[key]

    def commands_of(self, P) -> np.ndarray:
        """The commands (N, 5) as the actuators of plant ``P`` receive them: the logged ones,
        delayed by ``P["delay_s"]`` (``command_delay``, :func:`model.effects.delayed_commands`)."""
        delay = float(P["delay_s"])
        return self.cmd if delay <= 0 else delayed_commands(self.t, self.cmd, delay)

    def actual_inputs(self, P) -> tuple[np.ndarray, np.ndarray]:
        """Actual motor speeds (N, 4) and tilt (N,) of the plant ``P`` behind the commands
        (read-only: kept for the next plant with the same :data:`INPUT_PARAMS`, as a fit's
        linear parameters leave them)."""
        key = np.array([P[n] for n in INPUT_PARAMS], dtype=float).tobytes()  # exact: -0.0 is not 0.0
        if key not in self.inputs:
            if len(self.inputs) >= MAX_INPUTS:  # a profile search visits many: keep the latest
                del self.inputs[next(iter(self.inputs))]
            cmd = self.commands_of(P)
            omega = motor_speeds(cmd[:, :4], self.h, self.medium_for(P), P, self.y_smooth[:, 2])
            beta = servo_tilt(cmd[:, 4], self.h, P)
            self.inputs[key] = (_read_only(omega), _read_only(beta))
        return self.inputs[key]

    @property
    def base_states(self) -> np.ndarray:
        """The plant states (N, 18) of the logged outputs (:func:`~..plant.engine.plant_states`)
        with the motor speeds and tilt zero: the attitude's quaternions computed once, for this
        log and its copies with other commands or trusted intervals (read-only)."""
        if "base_states" not in self.shared:
            self.shared["base_states"] = _read_only(plant_states(self.y, np.zeros((self.n, 4)), np.zeros(self.n),
                                                                 euler_to_quat_np(self.y[:, 3:6])))
        return self.shared["base_states"]

    def increments(self, P, engine: Engine, columns=None, rows=None):
        """Model velocity increments ``h/2 (a(x_k, u_k) + a(x_k+1, u_k))`` of every interval.

        Parameters
        ----------
        P : Parameters or mapping
            The plant's parameters (a candidate's or the nominal ones).
        engine : Engine
        columns : sequence of int, optional
            Parameter indices: also return the increments' Jacobian with respect to them.
        rows : ndarray of int, optional
            Intervals to evaluate (default all).

        Returns
        -------
        inc : ndarray (n, 6)
        jac : ndarray (n, 6, len(columns)), only if ``columns`` is given
        """
        omega, beta = self.actual_inputs(P)
        pv = np.asarray(P.vector(), dtype=float)
        k = np.arange(self.n - 1) if rows is None else np.asarray(rows)
        # the states at both ends of every interval, gathered once from the states of the log
        ends = np.concatenate([k, k + 1])
        xk = self.base_states[ends]
        xk[:, 13:17] = omega[ends]
        xk[:, 17] = beta[ends]
        u = self.commands_of(P)[k]
        m = self.medium_for(P)[k].astype(float)
        uk = np.concatenate([u, u])
        mk = np.concatenate([m, m])
        half = 0.5 * self.h[k][:, None]
        if columns is None:
            a = engine.acc(xk, uk, pv, mk)
            return half * (a[: len(k)] + a[len(k):])
        a, J = engine.acc_jac(xk, uk, pv, mk, columns)
        inc = half * (a[: len(k)] + a[len(k):])
        jac = J[: len(k)] + J[len(k):]
        jac *= half[:, :, None]  # in place: the Jacobian is the largest array of a fit
        return inc, jac

    def smooth(self, e: np.ndarray) -> np.ndarray:
        """Weak-form average ``sum w e / sum w h`` over the trusted intervals (e: (N-1, ...))."""
        v = self.valid.astype(float)
        den = correlate1d(self.h * v, self.kernel, mode="constant")
        shape = e.shape
        flat = e.reshape(shape[0], -1) * v[:, None]
        num = correlate1d(flat, self.kernel, axis=0, mode="constant")
        return (num / np.maximum(den, 1e-12)[:, None]).reshape(shape)

    def trusting_band(self) -> "Prepared":
        """The samples with the switching band trusted: its intervals used, as where the model's
        own switching law holds (:mod:`analysis.gap.evidence.switching` decides)."""
        valid, untrusted = self.band_trusted
        return replace(self, valid=valid, untrusted=untrusted, band=np.zeros_like(self.band), media={}, inputs={})

    def with_commands(self, cmd: np.ndarray) -> "Prepared":
        """The samples with other commands (N, 5): the logged ones delayed, or another tilt."""
        return replace(self, cmd=cmd, media={}, inputs={})


#: The parameters the actual inputs depend on (:meth:`Prepared.actual_inputs`): the actuators'
#: (:data:`~..plant.inputs.ACTUATOR_PARAMS`), the switching depths (:meth:`Prepared.medium_for`)
#: and the command delay (:meth:`Prepared.commands_of`).
INPUT_PARAMS = ACTUATOR_PARAMS + ("z_delta", "z_hyst", "delay_s")
#: Most plants' actual inputs a :class:`Prepared` keeps (14 MB each for an hour's log at 100 Hz): a fit's
#: Gauss-Newton steps and a joint search's revisits need the latest few.
MAX_INPUTS = 4


def _read_only(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def prepare(log: FlightLog, params: Parameters | None = None, kernel_s: float = 0.3,
            ambiguity: float = 3.0) -> Prepared:
    """Smooth, derive the media and mark the trusted intervals of a validated log.

    Parameters
    ----------
    log : FlightLog
    params : Parameters, optional
        The nominal model (default Table I).
    kernel_s : float
        Length of the test function (s).
    ambiguity : float
        The depth is uncertain by ``ambiguity`` standard deviations of the smoothed depth:
        intervals whose medium differs between depths within that band (given the hysteresis
        history) are not trusted.
    """
    P = params or Parameters()
    t, y, cmd = log.t, log.y, log.cmd
    dt = float(np.median(np.diff(t)))
    sg = _sg_window(dt, 0.21)
    y_s = savgol_filter(y, sg, 2, axis=0, mode="interp")
    for j in (3, 5):  # angles: smooth the unwrapped angle
        y_s[:, j] = savgol_filter(np.unwrap(y[:, j]), sg, 2, mode="interp")
        y_s[:, j] = (y_s[:, j] + math.pi) % (2 * math.pi) - math.pi
    sigma = log.noise_sigma()
    # the depth decides the medium: a shorter, linear smoothing follows the sharp deceleration
    # of a water entry without lag (the medium switch times matter for the lag states)
    zw = _sg_window(dt, Z_WINDOW)
    y_s[:, 2] = savgol_filter(y[:, 2], zw, Z_ORDER, mode="interp")
    c0 = savgol_filter(np.eye(zw)[:, zw // 2], zw, Z_ORDER)  # the centre coefficients
    sigma_zs = kinematic_sigma(t, y, 2).filtered_sigma(2, c0)  # coloured noise is not averaged away
    if "medium" in log.extra:
        medium = np.asarray(log.extra["medium"], dtype=int)
        ambiguous = np.zeros(len(t), dtype=bool)
    else:
        medium = derive_medium(y_s[:, 2], P)
        ambiguous = _ambiguous(y_s[:, 2], sigma_zs * ambiguity, P, medium[0])
    if not np.isin(medium, (0, 1, 2)).all():
        raise MediumError(f"{log.source}: the medium cannot be derived (codes other than 0, 1, 2)")
    zs = y_s[:, 2]
    zone = np.where(zs < -SURFACE_ZONE, 0, np.where(zs > P["z_delta"] + SURFACE_ZONE, 2, 1))
    h = np.diff(t)
    switch = medium[:-1] != medium[1:]
    fast = _fast_entries(t, cmd, medium)
    gap = _near_gaps(t, float(log.meta.get("max_gap", np.inf)))

    def masks(amb):
        bad = switch | amb[:-1] | amb[1:] | gap
        bad = bad | np.concatenate([[False], bad[:-1]]) | np.concatenate([bad[1:], [False]])  # guard 1 interval
        # samples no model can be checked at (their medium unknown, or a plunge): the
        # re-simulation stops there too
        stop = fast | gap  # a re-simulation stops at a plunge and at a gap
        return ~(bad | fast), amb | np.concatenate([stop, [False]]) | np.concatenate([[False], stop])

    band = (switching_ambiguous(y_s, P, medium, sigma_zs * ambiguity) & ~ambiguous if "medium" not in log.extra
            else np.zeros(len(t), dtype=bool))
    valid, untrusted = masks(ambiguous | band)
    n_kernel = max(5, int(round(kernel_s / dt))) | 1
    kernel = np.hanning(n_kernel + 2)[1:-1]
    kernel /= kernel.sum()
    plunge = np.concatenate([fast | gap, [False]]) | np.concatenate([[False], fast | gap])
    return Prepared(log, t, h, y, y_s, cmd, medium, zone, valid, sigma, kernel,
                    np.diff(y[:, 6:12], axis=0), P, untrusted, band, masks(ambiguous), plunge=plunge)


#: Intervals within NEAR_GAP_S (s) of a gap (an interval longer than the log's ``max_gap``) are
#: not used: the smoothing (0.31 s at most) has no data across it.
NEAR_GAP_S = 0.16


def _near_gaps(t: np.ndarray, max_gap: float) -> np.ndarray:
    """Intervals that are gaps of the log (longer than ``max_gap``) or within :data:`NEAR_GAP_S`
    of one: each gap is a break, the log's pieces diagnosed together."""
    h = np.diff(t)
    gaps = np.flatnonzero(h > max_gap)
    out = np.zeros(len(h), dtype=bool)
    for k in gaps:
        out[(t[:-1] >= t[k] - NEAR_GAP_S) & (t[1:] <= t[k + 1] + NEAR_GAP_S)] = True
    return out


#: A water entry of propellers commanded above FAST_ENTRY_SPEED (rad/s, twice the water limit of
#: the standard actuator limits) within FAST_ENTRY_BEFORE s is a fast entry: the FAST_ENTRY_AFTER s
#: after it are not trusted.
FAST_ENTRY_SPEED, FAST_ENTRY_BEFORE, FAST_ENTRY_AFTER = 300.0, 0.3, 0.3


def _fast_entries(t, cmd, medium) -> np.ndarray:
    """Intervals just after the propellers enter the water while they were spinning at air
    speeds (a plunge). There the thrust, 640 times the air thrust at the same speed, hinges on
    the motors' state at the instant of the entry, which a motor lag carries over and the
    noisy depth times only to a few ms: no model can be checked there."""
    out = np.zeros(len(t) - 1, dtype=bool)
    entries = np.flatnonzero((medium[1:] == 2) & (medium[:-1] < 2)) + 1
    for k in entries:
        before = (t >= t[k] - FAST_ENTRY_BEFORE) & (t <= t[k])
        if np.abs(cmd[before, :4]).max(initial=0.0) > FAST_ENTRY_SPEED:
            out[(t[:-1] >= t[k] - 1e-9) & (t[:-1] < t[k] + FAST_ENTRY_AFTER)] = True
    return out


#: How far (m) beyond the nominal switching depths plausible switching laws may put them: a
#: propeller's coefficients change within a few millimetres of where (15) says, on its own
#: hub's depth or on the CoB's, with or without the hysteresis band.
SWITCH_MARGIN = 0.005


def switching_ambiguous(y_s: np.ndarray, P, medium: np.ndarray, band: float = 0.0) -> np.ndarray:
    """Samples whose medium plausible switching laws disagree on.

    The model's switching law (15) with its hysteresis band is a simulator's device; a real
    vehicle's body and propellers meet the water where and how the physics says, which no log
    tells to the millimetre. Samples are ambiguous where any of these laws would give another
    medium than the model's (``medium``), each widened by :data:`SWITCH_MARGIN` and by the
    depth's noise ``band``:

    * the body wet from z = 0, with any hysteresis band up to ``z_hyst``;
    * the propellers wet from the CoB's depth z_delta, with any hysteresis up to ``z_hyst``;
    * each propeller wet from its own hub depth ``z + (R r_i)_z`` = 0 (a tilted vehicle's
      propellers change medium one by one), with or without hysteresis.

    There the residual measures the switching law, not the model's physics: it feeds neither
    the map nor any candidate but ``surface_switching`` fitted beyond the margin.
    """
    from model.actuation import MOTORS, arm_signs

    z, phi, theta = y_s[:, 2], y_s[:, 3], y_s[:, 4]
    zd, zh = P["z_delta"], P["z_hyst"]
    m = SWITCH_MARGIN + band
    near = ((z > -zh - m) & (z < m)) | ((z > zd - zh - m) & (z < zd + m))
    a = P["l"] / math.sqrt(2.0)
    row = np.column_stack([-np.sin(theta), np.cos(theta) * np.sin(phi), np.cos(theta) * np.cos(phi)])
    hubs = np.array([[sx * a, sy * a, -P["z_t"]] for sx, sy in (arm_signs(k) for k in MOTORS)])
    d = z[:, None] + row @ hubs.T  # hub depths (N, 4)
    near |= ((d > -zh - m) & (d < m)).any(axis=1)
    wet = (medium == 2)[:, None]  # the model's propellers
    near |= (((d >= m) & ~wet) | ((d <= -zh - m) & wet)).any(axis=1)  # own depths say otherwise
    return near


def _ambiguous(z_s: np.ndarray, band: float, P, start: int) -> np.ndarray:
    """Samples whose medium the noisy depth cannot decide: the set of media reachable by the
    hysteresis logic (15) from every depth within ``band`` of the smoothed one is propagated
    along the log; where it holds more than one medium, the medium is unknown (a vehicle
    bobbing just above the surface may or may not have left the transition band). The set
    collapses again once the depth is decisively inside one medium."""
    zd, zh = P["z_delta"], P["z_hyst"]

    def nxt(m, z):
        deeper = int(z >= 0) + int(z >= zd)
        shallower = int(z >= -zh) + int(z >= zd - zh)
        return min(max(m, deeper), shallower)

    out = np.zeros(len(z_s), dtype=bool)
    possible = {int(start)}
    for i, z in enumerate(z_s.tolist()):
        lo, hi = z - band, z + band
        new = set()
        for m in possible:
            a, b = nxt(m, lo), nxt(m, hi)
            new.update(range(min(a, b), max(a, b) + 1))
        possible = new
        out[i] = len(possible) > 1
    return out
