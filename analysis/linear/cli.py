"""``alioth trim``, ``alioth stability``, ``alioth report`` (CONTRACTS) and ``alioth stta``."""

from __future__ import annotations

import math

from ..cli import emit_json
from ..params_cli import add_param_option, parameters_from

__all__ = ["register"]


def number(text: str) -> float:
    """A float argument; NaN and infinities pass here and are rejected with a clear message later."""
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"expected a number but got {text!r}") from None


def _print_point(d: dict) -> None:
    what = f" {d['motion']}, tilt {d['tilt']}, {d['motors']} motors" if d["point"] == "level" else ""
    print(f"{d['point']}{what} ({d['medium']}), beta = {d['beta']:.6f} rad, speed = {d['speed']:g} m/s")
    if d["point"] == "level":
        rng = "; ".join(f"[{a:+.4f}, {b:+.4f}]" for a, b in d["speed_range"]) or "none"
        print(f"  feasible speeds at this tilt (m/s, +-{d['speed_cap']:g} = open): {rng}")
        if d["tilt"] == "free":
            print("  feasible tilts at this speed (rad): "
                  + ("; ".join(f"[{a:+.6f}, {b:+.6f}]" for a, b in d["tilts"]) or "none"))
    if d["omega"] is None:
        print(f"  no trim: {d['reason']}")
        return
    print("  omega (rad/s): " + ", ".join(f"{w:.2f}" for w in d["omega"]))
    s = d["state"]
    print(f"  attitude: phi = {math.degrees(s['phi']):.2f} deg, theta = {math.degrees(s['theta']):.2f} deg; "
          f"nu = [{s['u']:.3f}, {s['v']:.3f}, {s['w']:.3f}] m/s")
    print(f"  feasible: {d['feasible']}" + ("" if d["feasible"] else f" ({d['reason']})"))
    print(f"  stability: {d['stability']} (least-stable real part {d['least_stable']:.4g} 1/s; "
          f"neutral modes of {', '.join(d.get('neutral_states', []))} not judged)")
    for m in d.get("modes", []):
        re, im = m["eigenvalue"]
        extra = (f"tau = {m['time_constant']:.3g} s" if m["time_constant"] else
                 f"doubling {m['doubling_time']:.3g} s" if m["doubling_time"] else "neutral")
        print(f"    {m['label']:<14} {re:+.4f} {im:+.4f}j  wn = {m['wn']:.4f} rad/s  zeta = {m['zeta']:.4f}  {extra}")
    if "controllability" in d:
        c = d["controllability"]
        print(f"  controllability: rank {c['rank']}/12 with the motors, {c['rank_with_beta']}/12 with beta; "
              f"log10 cond W({c['gramian_horizon_s']:g} s) = {c['gramian_log10_cond']}")
    for name, side in d.get("sides", {}).items():
        print(f"  side {name}: {side['stability']}, equilibrium {side['equilibrium']}, "
              f"w_dot = {side['nu_dot'][2]:.4g} m/s^2 ({side['where']})")


def _run_trim(args) -> int:
    from .stability import analyse
    from .trim import TrimError

    level_only = {"--motion": args.motion, "--medium": args.medium, "--motors": args.motors}
    if args.point == "level":
        from .level import analyse_level

        op = analyse_level(args.motion or "surge", args.speed, args.beta, args.medium or "water",
                           args.motors or "forward", parameters_from(args), details=True)
    else:
        given = [k for k, v in level_only.items() if v is not None]
        if given:
            raise TrimError(f"only --point level takes {', '.join(given)} (got --point {args.point})")
        op = analyse(args.point, args.beta, args.speed, parameters_from(args), details=True)
    d = op.to_json()
    if args.json is not None:
        emit_json(d, args.json)
    else:
        _print_point(d)
    return 0


def _run_stability(args) -> int:
    from .stability import sweep

    sw = sweep(args.point, args.beta_min, args.beta_max, args.n, args.speed, parameters_from(args),
               details=args.controllability)
    d = sw.to_json(modes=args.modes)
    if args.json is not None:
        emit_json(d, args.json)
    else:
        print(f"{sw.point}: {len(sw.points)} points, beta in [{args.beta_min:.4f}, {args.beta_max:.4f}]")
        for a, b in sw.feasible_intervals():
            print(f"  feasible on [{a:.6f}, {b:.6f}] rad")
        for a, b in sw.stable_intervals():
            print(f"  feasible and stable on [{a:.6f}, {b:.6f}] rad")
        for c in sw.crossings:
            print(f"  {c.kind} at beta = {c.beta:.6f} rad ({math.degrees(c.beta):.3f} deg): {c.description}")
    return 0


def _run_report(args) -> int:
    from .report import write_report

    paths = write_report(args.out, n=args.n, params=parameters_from(args))
    for p in paths:
        print(p)
    return 0


def _run_stta(args) -> int:
    from .stta import CHANNELS, check_numerically, stta

    table = stta(parameters_from(args))
    d = table.to_json()
    if args.check:
        d["check"] = check_numerically(table)
    if args.json is not None:
        emit_json(d, args.json)
        return 0
    for med in ("air", "water"):
        print(f"{med}: rho = K_M/K_T = {d[med]['rho'] * 1e3:.4f} mm")
        for ch in CHANNELS:
            s = table[med][ch]
            acc = "" if s.beta_acceleration is None else f"; acceleration {math.degrees(s.beta_acceleration):+.4f} deg"
            chk = ""
            if args.check and "difference" in d["check"][med][ch]:
                chk = f"; numerics {d['check'][med][ch]['difference']:+.1e} rad"
            print(f"  {ch:<5} {s.beta:+.10f} rad ({math.degrees(s.beta):+8.4f} deg)  {s.closed_form:<34} "
                  f"loses {s.lost}{', flips' if s.flips else ''}{', ' + s.erratum if s.erratum else ''}{acc}{chk}")
    return 0


def register(sub, name: str) -> None:
    """Add the subcommand ``name`` (``trim``, ``stability``, ``report`` or ``stta``)."""
    points = "hover, surface, station, dive, cruise, level"
    if name == "stta":
        p = sub.add_parser(name, help="singular thrust tilt angles: closed forms, values, sign flips")
        p.add_argument("--check", action="store_true",
                       help="also find them numerically from the linearisations and give the differences")
        p.add_argument("--json", nargs="?", const="-", default=None, metavar="FILE",
                       help="print one JSON object (or write it to FILE)")
        add_param_option(p)
        p.set_defaults(func=_run_stta)
    elif name == "trim":
        p = sub.add_parser(name, help="trim point, linearisation and stability")
        p.add_argument("--point", required=True, help=f"one of {points}")
        p.add_argument("--beta", type=number, default=None,
                       help="tilt (rad) in [-pi/2, pi/2]; default per point (level: solved, the tilt free)")
        p.add_argument("--speed", type=number, default=None,
                       help="m/s, dive (down positive, negative: ascent), cruise and level only")
        p.add_argument("--motion", default=None, help="level only: surge (default), sway or heave (down positive)")
        p.add_argument("--medium", default=None, help="level only: water (default), air or transition")
        p.add_argument("--motors", default=None,
                       help="level only: forward (default: 0 <= omega <= omega_max) or reversible "
                            "(|omega| <= omega_max)")
        p.add_argument("--json", nargs="?", const="-", default=None, metavar="FILE",
                       help="print one JSON object (or write it to FILE)")
        add_param_option(p)
        p.set_defaults(func=_run_trim)
    elif name == "stability":
        p = sub.add_parser(name, help="trim and stability over a sweep of beta")
        p.add_argument("--point", required=True, help=f"one of {points}")
        p.add_argument("--beta-min", type=number, default=-math.pi / 2, help="rad (default -pi/2)")
        p.add_argument("--beta-max", type=number, default=math.pi / 2, help="rad (default pi/2)")
        p.add_argument("--n", type=int, default=181, help="number of points (default 181)")
        p.add_argument("--speed", type=number, default=None, help="m/s, dive and cruise only")
        p.add_argument("--modes", action="store_true", help="include the modes of every point")
        p.add_argument("--controllability", action="store_true", help="include the controllability of every point")
        p.add_argument("--json", nargs="?", const="-", default=None, metavar="OUT",
                       help='write {"points": [...], "crossings": [...]} to OUT (or print it)')
        add_param_option(p)
        p.set_defaults(func=_run_stability)
    elif name == "report":
        p = sub.add_parser(name, help="the trim and stability report (Markdown, HTML, PNG)")
        p.add_argument("--out", default="out", help="output directory (default out)")
        p.add_argument("--n", type=int, default=181, help="points per beta sweep (default 181)")
        add_param_option(p)
        p.set_defaults(func=_run_report)
    else:
        raise ValueError(f"analysis.linear.cli has no subcommand {name!r}")
