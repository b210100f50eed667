"""Flight logs with the faults real data has, and in wrong frames, for the refusal checks.

Written apart from :mod:`analysis.gap.checks.refusals` (its own numpy rotation, its own noise): the
checks must pass every faulty-but-right log and refuse every wrong-frame one.

Faults (each returns a new :class:`FlightLog`): :func:`coloured` (the synthetic flight's white
noise replaced by first-order filtered noise, 0.15 s, of the same RMS, as an estimator's
output), :func:`delayed` (state channels logged late relative to the commands, by group),
:func:`jittered` (timestamps with Gaussian jitter), :func:`dropped` (random rows and a burst
removed), :func:`faulty` (all of them). Wrong frames: :data:`WRONG`, with the refusal
:data:`EXPECTED` of each.

Run as a script, it prints the margins of docs/diagnosis.md ("Refusals"): the checks'
statistics on good logs (every synthetic effect, several seeds, ``repeat=2``, ``measured``,
the ULog writer, every fault, 100 and 250 Hz) against those on wrong-frame logs::

    .venv/bin/python tests/integration/log_variants.py [--seeds N]
"""

from __future__ import annotations

import math
import sys

import numpy as np

from analysis.gap.errors import FrameError
from analysis.gap.log.flightlog import FlightLog
from analysis.gap.log.synth import Noise

STATES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
C = {c: i for i, c in enumerate(STATES)}
GROUPS = {"position": (0, 1, 2), "attitude": (3, 4, 5), "velocity": (6, 7, 8), "rates": (9, 10, 11)}


def _copy(log: FlightLog, t=None, y=None, cmd=None, extra=None, tag="") -> FlightLog:
    return FlightLog(log.t.copy() if t is None else t, log.y.copy() if y is None else y,
                     log.cmd.copy() if cmd is None else cmd,
                     {k: v.copy() for k, v in log.extra.items()} if extra is None else extra,
                     f"{log.source}{'+' if log.source else ''}{tag}")


def _wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def coloured(result, rng: np.random.Generator, tau: float = 0.15) -> FlightLog:
    """The noise-free flight of a :class:`SynthResult` with AR(1) noise of the synth's RMS."""
    flight, log = result.flight, result.log
    dt = float(np.median(np.diff(flight.t)))
    a = math.exp(-dt / tau)
    sig = Noise().sigmas()
    n = np.empty_like(flight.y)
    e = rng.standard_normal(flight.y.shape)
    n[0] = e[0]
    b = math.sqrt(1 - a * a)
    for k in range(1, len(n)):
        n[k] = a * n[k - 1] + b * e[k]
    n *= sig / np.sqrt(np.mean(n * n, axis=0))
    y = flight.y + n
    y[:, 5] = _wrap(y[:, 5])
    return _copy(log, y=y, tag="coloured")


def delayed(log: FlightLog, delays: dict) -> FlightLog:
    """State groups (``position attitude velocity rates``) as they were ``delays[g]`` s earlier."""
    y = log.y.copy()
    for g, d in delays.items():
        for j in GROUPS[g]:
            src = np.unwrap(log.y[:, j]) if j == 5 else log.y[:, j]
            v = np.interp(log.t - d, log.t, src)
            y[:, j] = _wrap(v) if j == 5 else v
    return _copy(log, y=y, tag="delayed")


def jittered(log: FlightLog, rng: np.random.Generator, sigma: float = 1.5e-3) -> FlightLog:
    """Timestamps with Gaussian jitter ``sigma`` (s), kept strictly increasing."""
    dt = np.diff(log.t)
    lim = 0.4 * np.minimum(np.r_[dt[0], dt], np.r_[dt, dt[-1]])
    return _copy(log, t=log.t + np.clip(sigma * rng.standard_normal(len(log.t)), -lim, lim), tag="jitter")


def dropped(log: FlightLog, rng: np.random.Generator, fraction: float = 0.02, burst: int = 5) -> FlightLog:
    """``fraction`` of the rows removed at random, and one burst of ``burst`` rows."""
    n = len(log.t)
    keep = rng.random(n) > fraction
    s = n // 3
    keep[s:s + burst] = False
    keep[0] = keep[-1] = True
    return _copy(log, t=log.t[keep], y=log.y[keep], cmd=log.cmd[keep],
                 extra={k: v[keep] for k, v in log.extra.items()}, tag="dropped")


def faulty(result, seed: int = 0) -> FlightLog:
    """Every fault at once: coloured noise, states 20-50 ms late, jitter, dropped rows."""
    rng = np.random.default_rng(seed)
    log = coloured(result, rng)
    log = delayed(log, {"position": 0.04, "attitude": 0.02, "velocity": 0.03, "rates": 0.05})
    return dropped(jittered(log, rng), rng)


def _rot(e: np.ndarray) -> np.ndarray:
    """Body-to-NED rotations (N, 3, 3) of ZYX Euler angles (N, 3)."""
    cf, sf, ct, st, cp, sp = (np.cos(e[:, 0]), np.sin(e[:, 0]), np.cos(e[:, 1]), np.sin(e[:, 1]),
                              np.cos(e[:, 2]), np.sin(e[:, 2]))
    return np.stack([np.stack([cp * ct, cp * st * sf - sp * cf, sp * sf + cp * cf * st], -1),
                     np.stack([sp * ct, sp * st * sf + cp * cf, -cp * sf + sp * cf * st], -1),
                     np.stack([-st, ct * sf, ct * cf], -1)], 1)


def _negate(*cols):
    def f(y):
        for c in cols:
            y[:, C[c]] = -y[:, C[c]]
        return y
    return f


def _enu(y, heading=True):
    y[:, [0, 1]] = y[:, [1, 0]]
    y[:, 2] = -y[:, 2]
    if heading:
        y[:, 5] = _wrap(math.pi / 2 - y[:, 5])
    return y


def _earth(y):
    y[:, 6:9] = np.einsum("nij,nj->ni", _rot(y[:, 3:6]), y[:, 6:9])
    return y


#: Wrong-frame variants: name -> the mistake applied to the states (N, 12) in place.
WRONG = {
    "altitude": _negate("z"),
    "flip_z_w": _negate("z", "w"),
    "enu": _enu,
    "enu_position": lambda y: _enu(y, heading=False),
    "body_flu": _negate("v", "w", "q", "r", "theta", "psi"),
    "flu_body": _negate("v", "w", "q", "r"),
    "earth_velocity": _earth,
}
#: The refusal each must give: (checks that may refuse it first, likely mistake, words of the message).
#: z and w flipped together keep z dot = (R nu)_z but for the attitude terms: the kinematics
#: refuse it where the vehicle moves tilted, and the vehicle's hovering with idle motors always.
EXPECTED = {
    "altitude": ("position_kinematics", "altitude", "z looks up-positive"),
    "flip_z_w": ("position_kinematics air_idle", "altitude_climb", "z and w look up-positive"),
    "enu": ("position_kinematics", "enu", "East-North-Up"),
    "enu_position": ("position_kinematics", "enu_position", "East-North-Up"),
    "body_flu": ("position_kinematics", "flu", "forward-left-up"),
    "flu_body": ("position_kinematics", "flu_body", "forward-left-up"),
    "earth_velocity": ("position_kinematics", "earth_velocity", "earth-frame"),
}
ERROR = {name: FrameError for name in WRONG}


def wrong(log: FlightLog, name: str) -> FlightLog:
    """``log`` with the mistake ``name`` of :data:`WRONG`."""
    y = log.y.copy()
    y[:, 5] = np.unwrap(y[:, 5])
    y = WRONG[name](y)
    y[:, 5] = _wrap(y[:, 5])
    return _copy(log, y=y, tag=name)


# --- the margins ---------------------------------------------------------------------------------

def summary(results) -> dict:
    """The statistics of :func:`analysis.gap.checks.refusals.check_log` that the margins are stated in."""
    by = {r.name: r for r in results}
    rels = [v for n in ("position_kinematics", "attitude_kinematics") for v in by[n].statistics.values()
            if isinstance(v, dict) and v.get("tested")]
    out = {"residual_ratio": min(by[n].statistics.get("residual_ratio", math.nan)
                                 for n in ("position_kinematics", "attitude_kinematics")),
           "min_correlation": min((v["correlation"] for v in rels), default=math.nan),
           "max_slope_dev": max((abs(math.log(abs(v["slope"]))) for v in rels if v["slope"]), default=math.nan),
           "thrust_ratio": by["air_thrust"].statistics.get("ratio", math.nan),
           "water_mg": by["water_thrust"].statistics.get("median_mg", math.nan),
           "fall_g": by["air_idle"].statistics.get("fall_g", math.nan)}
    failed = [r for r in results if r.passed is False]
    out["outcome"] = "pass" if not failed else f"{failed[0].name}/{failed[0].statistics.get('likely')}"
    return out


def good_logs(seeds=(101,)):
    """``(name, FlightLog)`` of right logs: every effect, repeat, measured, ULog, faults, 250 Hz."""
    import tempfile
    from pathlib import Path

    from analysis.gap.log.read import read_log
    from analysis.gap.log.synth import EXTENSIONS, synth
    from analysis.gap.log.ulog import write_ulog
    from model.effects import EFFECTS

    for seed in seeds:
        for effect in ("none",) + EFFECTS + EXTENSIONS:
            r = synth(() if effect == "none" else (effect,), seed=seed)
            yield f"{effect} s{seed}", r.log
            if effect == "none":
                yield f"none s{seed} coloured", coloured(r, np.random.default_rng(seed))
                yield f"none s{seed} delayed 20-50 ms", delayed(r.log, {"position": 0.04, "attitude": 0.02,
                                                                       "velocity": 0.0, "rates": 0.05})
                yield f"none s{seed} jitter", jittered(r.log, np.random.default_rng(seed))
                yield f"none s{seed} dropped", dropped(r.log, np.random.default_rng(seed))
                yield f"none s{seed} all faults", faulty(r, seed)
        yield f"surface_thrust_loss s{seed} repeat 2", synth(("surface_thrust_loss",), seed=seed, repeat=2).log
        r = synth(("motor_lag",), seed=seed, measured=True)
        yield f"motor_lag s{seed} measured", r.log
        with tempfile.TemporaryDirectory() as d:
            write_ulog(r.log, Path(d) / "log.ulg")
            yield f"motor_lag s{seed} ulog", read_log(Path(d) / "log.ulg")
        r = synth((), seed=seed, dt=0.004)
        yield f"none s{seed} 250 Hz", r.log
        yield f"none s{seed} 250 Hz all faults", faulty(r, seed)


def main(argv=None) -> int:
    import argparse

    from analysis.gap.checks.refusals import check_log

    ap = argparse.ArgumentParser(description="margins of the refusal checks")
    ap.add_argument("--seeds", type=int, default=2)
    args = ap.parse_args(argv)
    rows = []
    for name, log in good_logs(tuple(201 + i for i in range(args.seeds))):
        rows.append((name, "good", summary(check_log(log))))
        if "none" in name or "ulog" in name:
            for w in WRONG:
                rows.append((f"{name} {w}", w, summary(check_log(wrong(log, w)))))
    head = f"{'log':44s} {'ratio':>7s} {'min c':>6s} {'|ln s|':>6s} {'T/W':>7s} {'water':>8s} {'fall':>6s}  outcome"
    print(head)
    for name, kind, s in rows:
        print(f"{name:44s} {s['residual_ratio']:7.3g} {s['min_correlation']:6.3f} {s['max_slope_dev']:6.3f} "
              f"{s['thrust_ratio']:7.3g} {s['water_mg']:8.3g} {s['fall_g']:6.2f}  {s['outcome']}")
    good = [s for _, k, s in rows if k == "good"]
    print("\ngood logs:", len(good), "refused:", sum(s["outcome"] != "pass" for s in good))
    print(f"  least residual ratio of a correction {min(s['residual_ratio'] for s in good):.3g} (refused below 0.25)")
    print(f"  min correlation {min(s['min_correlation'] for s in good):.3f} (threshold 0.5); "
          f"max |ln slope| {max(s['max_slope_dev'] for s in good):.3f} (threshold ln 2 = 0.693)")
    print(f"  thrust ratio {min(s['thrust_ratio'] for s in good):.3f}..{max(s['thrust_ratio'] for s in good):.3f} "
          f"(threshold 0.33..3); water {max(s['water_mg'] for s in good):.3g} m g (threshold 50)")
    for w in WRONG:
        bad = [(n, s) for n, k, s in rows if k == w]
        right = sum(s["outcome"].split("/")[0] in EXPECTED[w][0].split() and s["outcome"].endswith(f"/{EXPECTED[w][1]}")
                    for _, s in bad)
        print(f"{w:15s}: {right}/{len(bad)} refused as expected; residual ratio "
              f"{max(s['residual_ratio'] for _, s in bad):.3g} max; min correlation "
              f"{min(s['min_correlation'] for _, s in bad):+.3f}..{max(s['min_correlation'] for _, s in bad):+.3f}, "
              f"thrust ratio {max(s['thrust_ratio'] for _, s in bad):.3g} max, water {min(s['water_mg'] for _, s in bad):.3g} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
