"""``alioth synth``, ``alioth diagnose``, ``alioth fleet`` and ``alioth convert``: the command-line
side of the gap diagnosis."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["register"]


def register(sub, name: str) -> None:
    """Add the parser of subcommand ``name`` (``synth``, ``diagnose``, ``fleet`` or ``convert``)."""
    if name == "synth":
        p = sub.add_parser("synth", help="a synthetic flight log of the standard mission",
                           description="Fly the standard mission closed loop on the truth plant with "
                                       "effects switched on (dithered commands, sensor noise) and write "
                                       "the log (CSV, or ULog if OUT ends in .ulg) and OUT.truth.json.")
        p.add_argument("--effect", required=True, metavar="NAME[,NAME...]",
                       help="effects to switch on: none, or names of the library "
                            "(quadratic_damping, air_drag, beta_hydrodynamics, motor_lag, servo_lag, "
                            "partial_submersion, surface_thrust_loss, surface_switching, command_delay, "
                            "parameter_error) or the extension surface_waves, separated by commas")
        p.add_argument("--out", required=True, metavar="LOG.csv", help="the log to write")
        p.add_argument("--seed", type=int, default=0, help="seed of the dither and the noise (default 0)")
        p.add_argument("--repeat", type=int, default=1, metavar="N",
                       help="fly the mission N times back to back into one log (default 1)")
        p.add_argument("--measured", action="store_true",
                       help="also log measured motor speeds omega_meas1..4 and tilt beta_meas")
        p.add_argument("--truth", action="append", default=[], metavar="NAME=VALUE",
                       help="a truth-plant parameter other than the effects' defaults (repeatable), e.g. "
                            "--truth tau_m_air=0.03: the value is in the truth sidecar")
        p.set_defaults(func=_synth)
    elif name == "diagnose":
        from analysis.params_cli import add_param_option

        p = sub.add_parser("diagnose", help="sim-to-real gap diagnosis of a flight log",
                           description="Where the model and a flight log differ, which unmodelled effect "
                                       "causes it, and how far the gap shrinks once it is added.")
        p.add_argument("log", metavar="LOG", help="flight log: CSV (CONTRACTS columns) or PX4 ULog")
        p.add_argument("--json", default="-", metavar="OUT", help="write the JSON here (default: stdout)")
        p.add_argument("--report", metavar="OUT.html", help="also write a self-contained HTML report")
        _add_log_options(p)
        p.add_argument("--fmu-out", metavar="PATH",
                       help="also write the calibrated FMU: the model with the accepted causes' fitted parameters "
                            "as its defaults, the log's name, hash and the date in modelDescription.xml")
        p.add_argument("--no-ceiling", action="store_true", help="skip the black-box ceiling (faster)")
        p.add_argument("--noise", choices=("data", "log"), default="data",
                       help="the noise floor's standard deviations: estimated from the data (default), or the "
                            "estimator's own variances the log carries (sigma_* columns; the correlation is "
                            "still estimated from the data)")
        p.add_argument("--skip-check", action="append", default=[], metavar="NAME",
                       help="for experts: do not run this refusal check (repeat, or separate by commas): "
                            "position_kinematics, attitude_kinematics, air_idle, air_thrust, water_thrust "
                            "(docs/diagnosis.md, Refusals)")
        p.add_argument("--checks-only", action="store_true",
                       help="only validate the log and run the refusal checks: the JSON holds their "
                            "statistics (exit 2 if the log is refused)")
        add_param_option(p)
        p.set_defaults(func=_diagnose)
    elif name == "fleet":
        _register_fleet(sub)
    elif name == "convert":
        from analysis.params_cli import add_param_option

        p = sub.add_parser("convert", help="a PX4 ULog as the flight-log CSV, with the mapping used",
                           description="Write a PX4 ULog as the CSV of CONTRACTS (z = 0 at the water surface) and "
                                       "print the mapping used (topic.field -> column, conversion); check it, edit "
                                       "the CSV if need be, and diagnose that.")
        p.add_argument("log", metavar="LOG.ulg", help="PX4 ULog")
        p.add_argument("--out", required=True, metavar="LOG.csv", help="the CSV to write")
        _add_ulog_options(p)
        _add_surface_option(p)
        add_param_option(p)
        p.set_defaults(func=_convert)
    else:  # pragma: no cover - analysis.cli only routes these four names here
        raise ValueError(f"analysis.gap.cli has no subcommand {name!r}")


def _register_fleet(sub) -> None:
    from analysis.params_cli import add_param_option

    p = sub.add_parser("fleet", help="many flights of one vehicle diagnosed together",
                       description="Diagnose every flight log (CSV or ULog) alone, in parallel, then all together: "
                                   "the vehicle's causes pooled over the flights (held out by flight), each flight's "
                                   "own fit of their parameters, and the flights after which they change. An "
                                   "interrupted fleet resumes (--store). See docs/fleet.md.")
    p.add_argument("logs", nargs="+", metavar="LOG", help="flight logs, or folders of logs (*.csv, *.ulg, in name order)")
    p.add_argument("--json", required=True, metavar="OUT", help="write the fleet's JSON here ('-': stdout)")
    p.add_argument("--report", metavar="OUT.html", help="also write a self-contained HTML report")
    p.add_argument("--fmu-out", metavar="PATH",
                   help="also write the calibrated FMU: the model with the fleet's causes, its flights (names, "
                        "SHA-256) in modelDescription.xml")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on this Dask scheduler (e.g. tcp://10.0.0.5:8786) instead of an embedded local cluster")
    p.add_argument("--workers", type=int, metavar="N",
                   help="worker processes of the embedded cluster (default: one per core; 0: in this process, no Dask)")
    p.add_argument("--store", metavar="DIR",
                   help="where the flights' results are kept, to resume (default: OUT without its suffix, .parts)")
    p.add_argument("--restart", action="store_true", help="forget the results kept in --store")
    _add_log_options(p)
    p.add_argument("--no-ceiling", action="store_true", help="skip the black-box ceiling (faster)")
    p.add_argument("--noise", choices=("data", "log"), default="data",
                   help="the noise floor's standard deviations: from the data (default) or the log's sigma_* columns")
    p.add_argument("--skip-check", action="append", default=[], metavar="NAME",
                   help="for experts: do not run this refusal check (as alioth diagnose)")
    p.add_argument("--progress", action="store_true", help="show the progress bars even when stderr is not a terminal")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    add_param_option(p)
    p.set_defaults(func=_fleet)


def _fleet(args) -> int:
    from analysis.cli import emit_json
    from analysis.params_cli import parameters_from

    from .checks.refusals import Refusals, parse_skip
    from .diagnose import Settings
    from .fleet import FleetOptions, run_fleet

    params = parameters_from(args)
    settings = Settings(ceiling=not args.no_ceiling, noise=args.noise, refusals=Refusals(skip=parse_skip(args.skip_check)))
    options = FleetOptions(params=dict(params.overrides), settings=settings, max_gap=args.max_gap, min_duration=args.min_duration,
                           omega_scale=args.omega_scale, beta=args.beta, tilt_channel=args.tilt_channel,
                           surface_z=args.surface_z)
    out = None if args.json in ("-", "") else Path(args.json)
    store = Path(args.store) if args.store else (out.with_suffix(".parts") if out else Path("fleet.parts"))
    for target, flag in ((out, "--json"), (args.report and Path(args.report), "--report"),
                         (args.fmu_out and Path(args.fmu_out), "--fmu-out")):
        if target and target.parent and not target.parent.exists():
            raise ValueError(f"{flag}: folder {str(target.parent)!r} does not exist")
    progress = not args.no_progress and (sys.stderr.isatty() or args.progress)
    try:
        res = run_fleet(args.logs, options, store=store, scheduler=args.scheduler, workers=args.workers,
                        progress=progress, restart=args.restart)
    except KeyboardInterrupt:
        print(f"alioth fleet: interrupted; the flights done are kept in {store}: run the same command again to "
              f"resume", file=sys.stderr)
        return 130
    obj = res.json
    for e in obj["flights"]:
        if e["refused"]:
            print(f"alioth fleet: {e['name']}: refused: {e['refused']}", file=sys.stderr)
    if args.report:
        from .fleet.report import write_report

        write_report(obj, args.report)
        obj["report"] = str(args.report)
    if args.fmu_out:
        from .fleet.calibrated import write_fleet_fmu

        fmu = write_fleet_fmu(obj, res.jobs, params, args.fmu_out)
        obj["fmu"] = fmu.to_json()
        print(f"alioth fleet: wrote the calibrated FMU {fmu.path} ({len(fmu.params)} default(s) changed)",
              file=sys.stderr)
    emit_json(obj, None if out is None else str(out))
    v = obj["vehicle"]
    said = (f"vehicle {v['verdict']} (causes: {', '.join(v['causes']) or '-'}, shrink {v['gap']['shrink']:.2f})"
            if v else "no fleet diagnosis (fewer than two flights not refused)")
    print(f"alioth fleet: {len(obj['flights'])} flights ({res.ran} diagnosed, {res.stored} kept from {store}, "
          f"{obj['fleet']['refused']} refused); {said}; {len(obj['changes'])} change(s)"
          + (f"; wrote {out}" if out else ""), file=sys.stderr)
    return 0


def _add_ulog_options(p) -> None:
    p.add_argument("--omega-scale", type=float, default=None, metavar="RAD_S",
                   help="ULog only: motor speed of a full motor command (actuator_motors.control 1 or the PWM "
                        "maximum; default 2500)")
    p.add_argument("--beta", type=float, default=None, metavar="VALUE",
                   help="ULog only: a fixed tilt (rad) for a log without a tilt signal")
    p.add_argument("--tilt-channel", type=int, default=None, metavar="N",
                   help="ULog only: the actuator_outputs channel (1-based, MAIN N) of the tilt servo")


def _surface_z(text: str):
    if text.strip().lower() == "auto":
        return "auto"
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number (m) or 'auto' but got {text!r}") from None


def _add_log_options(p) -> None:
    """The options of reading a log, shared by ``diagnose`` and ``fleet``."""
    p.add_argument("--max-gap", type=float, default=0.1, metavar="S",
                   help="longest allowed gap between samples (s, default 0.1)")
    p.add_argument("--min-duration", type=float, default=20.0, metavar="S",
                   help="shortest log diagnosed (s, default 20)")
    _add_ulog_options(p)
    _add_surface_option(p)


def _add_surface_option(p) -> None:
    p.add_argument("--surface-z", type=_surface_z, default=None, metavar="Z",
                   help="NED z (m) of the water surface in the log's frame, or 'auto' to estimate it from the "
                        "dynamics; default: estimated for a ULog, z = 0 for a CSV (CONTRACTS)")


def _read(args, checks=None, validated: bool = True):
    """The log of ``args.log`` (ULog options applied) and its kind, ``ulog`` or ``csv``."""
    from .log.read import read_any

    return read_any(args.log, checks, args.omega_scale, args.beta, args.tilt_channel, validated)


def _say(lines) -> None:
    for line in lines:
        print(line, file=sys.stderr)


def _synth(args) -> int:
    from model.parameters import Parameters

    from .log.synth import parse_effects, synth, write_synth

    effects = parse_effects(args.effect)
    if args.repeat < 1:
        raise ValueError(f"--repeat must be at least 1 but was {args.repeat}")
    out = Path(args.out)
    if out.parent and not out.parent.exists():
        raise ValueError(f"--out: folder {str(out.parent)!r} does not exist")
    truth = {}
    for item in args.truth:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--truth expects NAME=VALUE but got {item!r}")
        try:
            truth[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"--truth {name.strip()}: {value!r} is not a number") from None
    Parameters().replace(**truth)  # an unknown name or a value out of its domain is named here
    result = synth(effects, seed=args.seed, repeat=args.repeat, measured=args.measured, plant=truth)
    side = write_synth(result, out)
    log = result.log
    print(f"alioth synth: wrote {out} ({len(log)} rows, {log.duration:.1f} s, effects: "
          f"{', '.join(effects) or 'none'}; truth in {side})")
    return 0


def _diagnose(args) -> int:
    from analysis.cli import emit_json
    from analysis.params_cli import parameters_from

    from .checks.refusals import Refusals, parse_skip, refuse
    from .diagnose import Settings, diagnose
    from .log.convert import mapping_lines, surface_line
    from .log.surface import resolve_surface
    from .log.validate import Checks

    params = parameters_from(args)
    refusals = Refusals(skip=parse_skip(args.skip_check))
    checks = Checks(max_gap=args.max_gap, min_duration=args.min_duration)
    log, kind = _read(args, checks)
    surface = resolve_surface(log, params, args.surface_z, kind)
    # said once the log is accepted: a refused log gets its one line only (CONTRACTS)
    info = ([f"alioth diagnose: {args.log} mapped as"] + mapping_lines(log) if kind == "ulog" else [])
    info += [f"alioth diagnose: {surface_line(surface)}"] + [f"alioth diagnose: note: {n}" for n in surface.notes]
    if args.checks_only:
        from .output.record import clean

        results = refuse(surface.apply(log), params, refusals)
        _say(info)
        emit_json(clean({"log": log.source, "checks": [r.to_json() for r in results]}),
                  None if args.json in ("-", "") else args.json)
        return 0
    result = diagnose(log, params, Settings(ceiling=not args.no_ceiling, noise=args.noise, refusals=refusals),
                      surface=surface)
    _say(info)
    obj = result.to_json()
    if args.report:
        from .output.report import write_report

        write_report(result, args.report)
        obj["report"] = str(args.report)
    if args.fmu_out:
        from .output.calibrated import write_calibrated_fmu

        fmu = write_calibrated_fmu(result, args.fmu_out, args.log)
        obj["fmu"] = fmu.to_json()
        print(f"alioth diagnose: wrote the calibrated FMU {fmu.path} ({len(fmu.params)} default(s) changed)",
              file=sys.stderr)
    emit_json(obj, None if args.json in ("-", "") else args.json)
    if args.json not in ("-", ""):
        cause = obj["cause"] or "-"
        print(f"alioth diagnose: {obj['verdict']} (cause: {cause}, shrink {obj['gap']['shrink']:.2f}); "
              f"wrote {args.json}", file=sys.stderr)
    return 0


def _convert(args) -> int:
    from analysis.params_cli import parameters_from

    from .log.convert import convert, mapping_lines
    from .log.read import is_ulog

    path = Path(args.log)
    if not is_ulog(path):
        raise ValueError(f"alioth convert reads PX4 ULog files: {path} " +
                         ("does not exist" if not path.exists() else "is not one (no ULog header)"))
    params = parameters_from(args)
    log, _ = _read(args, validated=False)
    lines = [f"alioth convert: {path} mapped as"] + mapping_lines(log)
    lines += convert(log, args.out, params, args.surface_z)
    print("\n".join(lines))
    return 0
