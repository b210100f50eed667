"""Singular thrust tilt angles (STTAs): the tilts at which a channel of ``B_k(beta)`` loses its authority.

Every row of the control effectiveness (9)-(13) (:func:`model.actuation.control_effectiveness`)
is one scalar coefficient times one motor pattern, the paper's direction rows::

    X = c_X e_x     Y = c_Y e_y     Z = c_Z e_z     K = c_K e_phi    M = c_M e_theta    N = c_N e_psi

with ``e_phi = e_y`` and ``e_theta = -e_x``, so the four patterns ``e_z`` (heave), ``e_x`` (surge
and pitch), ``e_y`` (sway and roll) and ``e_psi`` (yaw) are orthogonal and each moves its own
rows only. Each coefficient is ``S sin(beta) + C cos(beta)`` (``K_T, K_M`` of the propellers'
medium, ``rho = K_M / K_T`` the torque-to-thrust ratio, m)::

    c_X = c_Y = sqrt2/2 K_T cos b                                   (10)
    c_Z = -K_T sin b                                                (10)
    c_K = sqrt2/2 (l K_T sin b - (K_M - z_t K_T) cos b)             (11), derived (E3a)
    c_M = sqrt2/2 (-l K_T sin b + (K_M + z_t K_T) cos b)            (12)
    c_N = -K_T l cos b - K_M sin b                                  (13), derived (E3b)

so the STTAs, the roots ``tan(beta) = -C / S`` in ``[-pi/2, pi/2]``, are::

    roll   tan b = (rho - z_t) / l       the e_y pattern gives pure sway force
    pitch  tan b = (rho + z_t) / l       the e_x pattern gives pure surge force
    yaw    tan b = -l / rho              the e_psi pattern gives nothing: rank B_k = 3
    X, Y   b = +-pi/2                    e_x, e_y give pure pitch, roll moments
    Z      b = 0                         the collective gives nothing: rank B_k = 3

Geometrically, the roll and pitch STTAs are where the line of the pattern's net thrust passes
through the CoB (the origin about which B_k is written): the thrust acts ``z_t`` above it and
the reaction torque ``K_M`` of the pattern acts like a further offset ``rho``. The roll and yaw
roots depend on the signs of erratum E3 (``docs/errata.md``); with the printed (11) and (13) they
would lie at ``-beta``. The pitch row (12) is as printed.

The *acceleration* STTAs are where the pattern's body *acceleration* ``M(beta)^-1 B_k`` loses the
channel: the mass matrix (30), (33) couples sway with roll (``-m dz - k Y_pdot``) and surge
with pitch (``m dz - k X_qdot``), so the line must pass through the effective centre of mass
``z_v`` or ``z_u`` below the CoB instead::

    roll   l tan b = rho - z_t - z_v(b),   z_v = (m dz + k Y_pdot) / (m - k Y_vdot)
    pitch  l tan b = rho + z_t + z_u(b),   z_u = (m dz - k X_qdot) / (m - k X_udot)

(implicit through ``dz(beta)``, (16); solved by Brent's method). A steady (trim) motion sees the
moment STTAs; the input gain of the linearised roll and pitch dynamics changes sign at the
acceleration ones. :func:`analysis.linear.controllability.singular_tilts` finds both numerically
from the linearisations; the tests compare.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from model import functions
from model.actuation import control_effectiveness
from model.dynamics import AIR, WATER
from model.parameters import Parameters
from model.printed import control_effectiveness_printed

from .trim import CHANNEL_PATTERNS

__all__ = [
    "ROWS",
    "PATTERNS",
    "MONOMIALS",
    "HAND_FORM",
    "Stta",
    "SttaTable",
    "coefficients",
    "casadi_form",
    "root_of",
    "acceleration_stta",
    "moment_stta",
    "stta",
    "authority_curves",
    "check_numerically",
]

#: Rows of B_k, their motor pattern and its name.
ROWS = ("X", "Y", "Z", "K", "M", "N")
PATTERNS = CHANNEL_PATTERNS
PATTERN_NAMES = {"X": "e_x", "Y": "e_y", "Z": "e_z", "K": "e_phi = e_y", "M": "e_theta = -e_x", "N": "e_psi"}
#: channel -> (row, what is lost, what the pattern still does at the STTA)
CHANNELS = {
    "roll": ("K", "roll", "sway force Y only (roll only through the sway-roll mass coupling)"),
    "pitch": ("M", "pitch", "surge force X only (pitch only through the surge-pitch mass coupling)"),
    "yaw": ("N", "yaw", "nothing: rank B_k = 3, yaw uncontrollable by the motors"),
    "X": ("X", "surge", "pitch moment M only"),
    "Y": ("Y", "sway", "roll moment K only"),
    "Z": ("Z", "heave", "nothing: rank B_k = 3, no vertical force"),
}
ERRATA = {"roll": "E3a", "yaw": "E3b"}
#: The monomials the coefficients are linear in, ``S`` and ``C`` are vectors over them.
MONOMIALS = ("l K_T", "z_t K_T", "K_M", "K_T")
_R = math.sqrt(2.0) / 2.0
#: The hand derivation (module notes): row -> (S, C) over MONOMIALS.
HAND_FORM = {
    "X": ((0, 0, 0, 0), (0, 0, 0, _R)),
    "Y": ((0, 0, 0, 0), (0, 0, 0, _R)),
    "Z": ((0, 0, 0, -1), (0, 0, 0, 0)),
    "K": ((_R, 0, 0, 0), (0, _R, -_R, 0)),
    "M": ((-_R, 0, 0, 0), (0, _R, _R, 0)),
    "N": ((0, 0, -1, 0), (-1, 0, 0, 0)),
}
_SIMPLE = {
    "K": "tan(beta) = ({M}/{T} - z_t) / l",
    "M": "tan(beta) = ({M}/{T} + z_t) / l",
    "N": "tan(beta) = -l {T} / {M}",
    "X": "cos(beta) = 0",
    "Y": "cos(beta) = 0",
    "Z": "sin(beta) = 0",
}
#: Acceleration STTAs: row -> (sign of z_t, numerator and denominator entries of M (0-based))
#: in ``l tan(beta) = rho +- z_t + M[n] / M[d]`` (module notes; yaw and heave are decoupled in M).
_ACCEL = {
    "K": (-1, (3, 1), (1, 1), "M_pv / M_vv = -(m dz(beta) + k Y_pdot) / (m - k Y_vdot)"),
    "M": (+1, (4, 0), (0, 0), "M_qu / M_uu = (m dz(beta) - k X_qdot) / (m - k X_udot)"),
    "Y": (-1, (3, 3), (1, 3), "M_pp / M_vp"),
    "X": (+1, (4, 4), (0, 4), "M_qq / M_uq"),
}
MEDIA = {"air": (AIR, "K_0T", "K_0M"), "water": (WATER, "K_1T", "K_1M")}


def coefficients(beta, K_T, K_M, l, z_t) -> dict:
    """The six row coefficients of ``B_k(beta)`` by the hand derivation (module notes).

    Parameters
    ----------
    beta : float or ndarray
        Tilt (rad).
    K_T, K_M : float
        Thrust and torque coefficients of the propellers' medium.
    l, z_t : float
        Half wheelbase and height of the propeller plane above the CoB (m).

    Returns
    -------
    dict
        ``{"X": c_X, ..., "N": c_N}``: row ``r`` of ``B_k`` is ``c_r`` times its pattern.
    """
    s, c = np.sin(beta), np.cos(beta)
    m = np.array([l * K_T, z_t * K_T, K_M, K_T])
    return {r: float(np.dot(S, m)) * s + float(np.dot(C, m)) * c for r, (S, C) in HAND_FORM.items()}


@lru_cache(maxsize=None)
def _casadi_rows() -> ca.Function:
    """``(beta, K_T, K_M, l, z_t) -> (c (6), rank-one residual (6x4), S (6), C (6))`` from the model's
    symbolic ``B_k``: ``c_r = B_k[r, :] . e_r / 4``, ``S = dc/dbeta`` and ``C = c`` at ``beta = 0``."""
    b, KT, KM, l, zt = (ca.SX.sym(n) for n in ("beta", "K_T", "K_M", "l", "z_t"))
    B = control_effectiveness(b, KT, KM, {"l": l, "z_t": zt})
    c = ca.vertcat(*[ca.dot(B[i, :].T, ca.DM(PATTERNS[r])) / 4 for i, r in enumerate(ROWS)])
    resid = ca.vertcat(*[B[i, :] - c[i] * ca.DM(PATTERNS[r]).T for i, r in enumerate(ROWS)])
    S = ca.substitute(ca.jacobian(c, b), b, 0)
    C = ca.substitute(c, b, 0)
    return ca.Function("stta_rows", [b, KT, KM, l, zt], [c, resid, S, C],
                       ["beta", "K_T", "K_M", "l", "z_t"], ["c", "resid", "S", "C"])


def casadi_form(row: str) -> tuple[np.ndarray, np.ndarray, float]:
    """``(S, C, err)`` of row ``row`` over :data:`MONOMIALS`, read off the model's CasADi ``B_k``.

    ``S`` and ``C`` are read exactly at ``beta = 0`` (``sin 0 = 0``, ``cos 0 = 1``) by evaluating
    at unit monomials; ``err`` is the largest deviation of the reconstruction
    ``S sin b + C cos b`` and of ``B_k[row] - c e_row`` at random points (zero iff the row is one
    coefficient times its pattern and bilinear as stated).
    """
    f = _casadi_rows()
    i = ROWS.index(row)

    def sc(KT, KM, l, zt):
        _, _, S, C = f(0.0, KT, KM, l, zt)
        return float(S[i]), float(C[i])

    base = np.array(sc(1, 0, 0, 0))
    vec = np.array([np.array(sc(1, 0, 1, 0)) - base, np.array(sc(1, 0, 0, 1)) - base,
                    np.array(sc(0, 1, 0, 0)), base])  # 4 monomials x (S, C)
    S, C = vec[:, 0], vec[:, 1]
    rng = np.random.default_rng(13)
    err = 0.0
    for _ in range(8):
        b, KT, KM, l, zt = rng.uniform(-1.5, 1.5), *rng.uniform(0.1, 2.0, 4)
        c, resid, _, _ = f(b, KT, KM, l, zt)
        m = np.array([l * KT, zt * KT, KM, KT])
        recon = np.dot(S, m) * math.sin(b) + np.dot(C, m) * math.cos(b)
        err = max(err, abs(float(c[i]) - recon), float(np.max(np.abs(np.array(resid)[i]))))
    return S, C, err


def _expr(vec, T: str, M: str) -> str:
    """A linear form over :data:`MONOMIALS` as text, scaled to a largest coefficient of 1, in
    parentheses if it has several terms."""
    names = (f"l {T}", f"z_t {T}", M, T)
    g = max(abs(v) for v in vec)
    terms = []
    for v, n in zip(vec, names):
        if abs(v) > 1e-12 * g:
            k = v / g
            coef = "" if abs(abs(k) - 1) < 1e-12 else f"{abs(k):.6g} "
            terms.append(("-" if k < 0 else "+", coef + n))
    text = " ".join(f"{sg} {t}" for sg, t in terms)
    text = text[2:] if text.startswith("+ ") else "-" + text[2:]
    return f"({text})" if len(terms) > 1 else text


def _ratio_text(S, C, T: str, M: str) -> str:
    """``tan(beta) = -C / S`` as text in the medium's symbols (common factors cancelled)."""
    if max(map(abs, S)) == 0:
        return "cos(beta) = 0"
    if max(map(abs, C)) == 0:
        return "sin(beta) = 0"
    num, den = -np.asarray(C, dtype=float), np.asarray(S, dtype=float)
    if np.all(den[np.abs(den) > 0] < 0):
        num, den = -num, -den
    factor = max(map(abs, num)) / max(map(abs, den))
    f = "" if abs(factor - 1) < 1e-12 else f"{factor:.6g} "
    return f"tan(beta) = {f}{_expr(num, T, M)} / ({_expr(den, T, M).strip('()')})"


def root_of(S: float, C: float) -> float:
    """The root of ``S sin b + C cos b`` in ``(-pi/2, pi/2]`` (``pi/2`` where ``S = 0``).

    Raises
    ------
    ValueError
        If ``S = C = 0`` (the row vanishes at every tilt).
    """
    if S == 0 and C == 0:
        raise ValueError("the coefficient vanishes at every tilt: no isolated singular angle")
    if S == 0:
        return math.pi / 2
    return math.atan(-C / S)


@dataclass(frozen=True)
class Stta:
    """One singular tilt of one medium.

    Attributes
    ----------
    medium : str
        ``air`` or ``water`` (the propellers' medium; the surface band uses ``air``).
    channel : str
        ``roll``, ``pitch``, ``yaw`` (moment rows) or ``X``, ``Y``, ``Z`` (force rows).
    row : str
        Row of ``B_k``.
    beta : float
        The root (rad) in ``(-pi/2, pi/2]``; for ``X``, ``Y`` also ``-pi/2`` (:attr:`betas`).
    lost, remaining : str
        What the pattern loses, and what it still does there.
    closed_form, casadi_form : str
        The hand-derived expression and the one read off the model's CasADi ``B_k``.
    flips : bool
        The coefficient changes sign across ``beta`` inside the range (the control direction
        of the channel reverses).
    sign_below, sign_above : int
        Sign of the coefficient just below and just above the root (0 outside the range).
    rank_B : int
        Rank of ``B_k`` at the root.
    erratum : str or None
        The erratum (``E3a``, ``E3b``) whose sign sets this root, None if it does not depend on one.
    beta_printed : float
        The root with the printed (10)-(13) (:mod:`model.printed`).
    beta_acceleration : float or None
        The acceleration STTA (roll and pitch; yaw and the forces: the same as ``beta``).
    acceleration_form : str
    """

    medium: str
    channel: str
    row: str
    beta: float
    lost: str
    remaining: str
    closed_form: str
    casadi_form: str
    flips: bool
    sign_below: int
    sign_above: int
    rank_B: int
    erratum: str | None
    beta_printed: float
    beta_acceleration: float | None = None
    acceleration_form: str = ""

    @property
    def betas(self) -> tuple[float, ...]:
        """Every root in ``[-pi/2, pi/2]`` (both ends where the root is at the range's end)."""
        return (-math.pi / 2, math.pi / 2) if abs(self.beta - math.pi / 2) < 1e-15 else (self.beta,)

    def to_json(self) -> dict:
        """JSON-ready (``beta`` in rad, ``beta_deg`` for reading)."""
        out = {"beta": self.beta, "beta_deg": math.degrees(self.beta), "lost": self.lost, "row": self.row,
               "pattern": PATTERN_NAMES[self.row], "remaining": self.remaining,
               "closed_form": self.closed_form, "casadi_form": self.casadi_form, "tan_beta": _tan(self.beta),
               "flips": self.flips, "sign_below": self.sign_below, "sign_above": self.sign_above,
               "rank_B": self.rank_B, "erratum": self.erratum, "beta_printed": self.beta_printed}
        if len(self.betas) > 1:
            out["betas"] = list(self.betas)
        if self.beta_acceleration is not None:
            out["beta_acceleration"] = self.beta_acceleration
            out["beta_acceleration_deg"] = math.degrees(self.beta_acceleration)
            out["acceleration_form"] = self.acceleration_form
        return out


def _tan(b):
    return None if abs(abs(b) - math.pi / 2) < 1e-15 else math.tan(b)


@dataclass(frozen=True)
class SttaTable:
    """The STTAs of every channel in air and water.

    Attributes
    ----------
    params : Parameters
    entries : dict
        ``{medium: {channel: Stta}}``.
    """

    params: Parameters
    entries: dict

    def __getitem__(self, medium: str) -> dict:
        return self.entries[medium]

    def to_json(self) -> dict:
        """``{"air": {...}, "water": {...}}``, each with ``roll``, ``pitch``, ``yaw``, ``forces``."""
        out = {"params": dict(self.params.overrides)}
        for med, rows in self.entries.items():
            _, kt, km = MEDIA[med]
            d = {"K_T": self.params[kt], "K_M": self.params[km], "rho": self.params[km] / self.params[kt]}
            for ch in ("roll", "pitch", "yaw"):
                d[ch] = rows[ch].to_json()
            d["forces"] = {ch: rows[ch].to_json() for ch in ("X", "Y", "Z")}
            out[med] = d
        out["note"] = ("beta: where the channel's own motor pattern stops producing it (moment about the CoB, "
                       "B_k rows); beta_acceleration: where it stops producing its acceleration (M^-1 B_k); "
                       "flips: the control direction reverses across beta")
        return out


def _sign(v: float, scale: float) -> int:
    return 0 if abs(v) <= 1e-12 * scale else (1 if v > 0 else -1)


def _printed_root(row: str, K_T, K_M, l, z_t, guess: float) -> float:
    """The root of the printed row's coefficient (:func:`model.printed.control_effectiveness_printed`)."""
    i = ROWS.index(row)
    pat = np.array(PATTERNS[row], dtype=float)

    def c(b):
        return float(control_effectiveness_printed(b, K_T, K_M, l, z_t)[i] @ pat) / 4

    grid = np.linspace(-math.pi / 2, math.pi / 2, 721)
    vals = np.array([c(b) for b in grid])
    roots = [brentq(c, grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15)
             for k in range(len(grid) - 1) if vals[k] * vals[k + 1] < 0 or vals[k] == 0]
    if not roots:
        return math.pi / 2 if abs(vals[-1]) < 1e-12 * np.max(np.abs(vals)) else math.nan
    return min(roots, key=lambda r: abs(abs(r) - abs(guess)))


def acceleration_stta(medium: str, row: str, params: Parameters | None = None) -> float:
    """Root of the acceleration authority of the pattern of row ``X``, ``Y``, ``K`` or ``M``.

    ``l sin b - (rho +- z_t + M[n](b) / M[d](b)) cos b = 0`` (:data:`_ACCEL`; module notes) with
    the model's mass matrix (7) at ``b``, by Brent's method on ``[-pi/2, pi/2]``; NaN if the
    coefficient does not change sign there. ``Z`` and ``N`` are decoupled in ``M``: their
    acceleration STTAs are the moment ones.
    """
    P = params or Parameters()
    med, kt, km = MEDIA[medium]
    p = P.vector()
    mass = functions.get("mass_matrix")
    rho, l, zt = P[km] / P[kt], P["l"], P["z_t"]
    sgn, num, den, _ = _ACCEL[row]

    def g(b):
        M = np.array(mass(b, p, med))
        return l * math.sin(b) - (rho + sgn * zt + M[num] / M[den]) * math.cos(b)

    grid = np.linspace(-math.pi / 2, math.pi / 2, 721)
    vals = [g(b) for b in grid]
    roots = [brentq(g, grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15)
             for k in range(len(grid) - 1) if vals[k] * vals[k + 1] < 0]
    return roots[0] if len(roots) == 1 else math.nan


def _moment_root(row: str, P: Parameters, kt: str, km: str) -> tuple[float, float, float, str]:
    """``(S, C, beta, closed form)`` of row ``row`` by the hand derivation, with the thrust and
    torque coefficients ``kt``, ``km`` of one medium."""
    l, zt = P["l"], P["z_t"]
    K_T, K_M = P[kt], P[km]
    m = np.array([l * K_T, zt * K_T, K_M, K_T])
    S_h, C_h = (np.array(v) for v in HAND_FORM[row])
    S, C = float(S_h @ m), float(C_h @ m)
    return S, C, root_of(S, C), _SIMPLE[row].format(T=kt, M=km)


def moment_stta(medium: str, channel: str, params: Parameters | None = None) -> tuple[float, str]:
    """``(beta, closed_form)`` of one channel's STTA in ``air`` or ``water``: the same as
    ``stta(params)[medium][channel]``, without the rest of the table (no scans)."""
    P = params or Parameters()
    _, kt, km = MEDIA[medium]
    _, _, beta, closed = _moment_root(CHANNELS[channel][0], P, kt, km)
    return beta, closed


def stta(params: Parameters | None = None) -> SttaTable:
    """The closed-form STTAs of every channel in air and water (module notes).

    Parameters
    ----------
    params : Parameters, optional
        Default: nominal.

    Returns
    -------
    SttaTable
    """
    P = params or Parameters()
    l, zt = P["l"], P["z_t"]
    entries = {}
    for med, (code, kt, km) in MEDIA.items():
        K_T, K_M = P[kt], P[km]
        ceff = functions.get("control_eff")
        rows = {}
        for ch, (row, lost, remaining) in CHANNELS.items():
            S, C, beta, closed = _moment_root(row, P, kt, km)
            S_c, C_c, _ = casadi_form(row)
            scale = math.hypot(S, C)
            d = 1e-6
            below = _sign(S * math.sin(beta - d) + C * math.cos(beta - d), d * scale) if beta - d >= -math.pi / 2 else 0
            above = _sign(S * math.sin(beta + d) + C * math.cos(beta + d), d * scale) if beta + d <= math.pi / 2 else 0
            if abs(beta - math.pi / 2) < 1e-15:  # at the range's end: compare with the other end
                below = _sign(S * math.sin(beta - d) + C * math.cos(beta - d), d * scale)
                above = _sign(S * math.sin(-beta + d) + C * math.cos(-beta + d), d * scale)
            flips = below != 0 and above != 0 and below != above and abs(beta) < math.pi / 2
            B = np.array(ceff(beta, P.vector())[1 if code == WATER else 0])
            rank = int(np.linalg.matrix_rank(B, tol=1e-9 * np.linalg.norm(B, 2)))
            acc, acc_form = None, ""
            if row in _ACCEL:
                sgn, _, _, ratio = _ACCEL[row]
                acc = acceleration_stta(med, row, P)
                acc_form = (f"l tan(beta) = {km}/{kt} {'+' if sgn > 0 else '-'} z_t + {ratio}"
                            f" (M of (7), k = {1 if code == WATER else 0})")
            rows[ch] = Stta(med, ch, row, beta, lost, remaining, closed,
                            _ratio_text(S_c, C_c, kt, km), flips, below, above, rank, ERRATA.get(ch),
                            _printed_root(row, K_T, K_M, l, zt, beta), acc, acc_form)
        entries[med] = rows
    return SttaTable(P, entries)


def authority_curves(betas, params: Parameters | None = None) -> dict:
    """``{medium: {row: c_row(betas) / max |c_row|}}``: each row's signed authority, normalised, for
    the report's plot (the closed form; the numerical one is in :mod:`.controllability`)."""
    P = params or Parameters()
    betas = np.asarray(betas, dtype=float)
    out = {}
    for med, (_, kt, km) in MEDIA.items():
        c = coefficients(betas, P[kt], P[km], P["l"], P["z_t"])
        out[med] = {r: v / max(np.max(np.abs(v)), 1e-300) for r, v in c.items()}
    return out


def check_numerically(table: SttaTable, n: int = 91) -> dict:
    """The closed forms of ``table`` against the numerical analysis of the linearisations.

    :func:`analysis.linear.controllability.singular_tilts` on ``n`` tilts per medium; for each
    channel the numerical roots nearest the closed-form ``beta`` and ``beta_acceleration`` and
    their differences (rad). Roots at the range's ends (``X``, ``Y`` at ``+-pi/2``) are not sign
    changes and are not found there.

    Returns
    -------
    dict
        ``{medium: {channel: {"beta", "difference", "beta_acceleration", "difference_acceleration"}}}``
        and ``"max_difference"`` over all.
    """
    from .controllability import singular_tilts

    out, worst = {}, 0.0
    for med, (code, _, _) in MEDIA.items():
        num = singular_tilts(code, table.params, n)
        d = {}
        for ch, s in table[med].items():
            e = {}
            acc = s.beta if s.beta_acceleration is None else s.beta_acceleration
            for kind, key, ref in (("wrench", "beta", s.beta), ("acceleration", "beta_acceleration", acc)):
                roots = num[kind][s.row]
                if roots and math.isfinite(ref):
                    r = min(roots, key=lambda x: abs(x - ref))
                    e[key] = r
                    e["difference" + key[4:]] = r - ref
                    worst = max(worst, abs(r - ref))
            d[ch] = e
        out[med] = d
    out["max_difference"] = worst
    return out
