"""``alioth build-fmu [--fmi-version {2,3}] [-o PATH]``: generate, compile and zip the FMU.

``--pilot``: the pilot FMU (the standard mission's controller, :mod:`fmu_build.pilot`) instead
of the plant; ``--mission``: the closed loop as an SSP and a container FMU
(:mod:`fmu_build.system`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["register", "DEFAULT_OUTPUT", "DEFAULT_OUTPUTS", "PILOT_OUTPUTS", "MISSION_OUTPUT"]

#: The FMU written without -o, by FMI version.
DEFAULT_OUTPUTS = {2: "build/MirsAlioth.fmu", 3: "build/MirsAlioth3.fmu"}
DEFAULT_OUTPUT = DEFAULT_OUTPUTS[2]
#: The pilot FMU written without -o, by FMI version.
PILOT_OUTPUTS = {2: "build/MirsAliothPilot.fmu", 3: "build/MirsAliothPilot3.fmu"}
#: The SSP written by --mission without -o (the container FMU goes beside it, as .fmu).
MISSION_OUTPUT = "build/MirsAliothMission.ssp"
DOCS = Path(__file__).resolve().parent.parent / "docs" / "fmu.md"


def _version(text: str) -> int:
    """argparse type of --fmi-version: 2 or 3, anything else a clear error."""
    if text.strip() in ("2", "2.0"):
        return 2
    if text.strip() in ("3", "3.0"):
        return 3
    raise argparse.ArgumentTypeError(f"unknown FMI version {text!r}: expected 2 (FMI 2.0) or 3 (FMI 3.0)")


def _report(report) -> None:
    for note in report.notes:
        print(note)
    per = ", ".join(f"{name} {s:.2f} s" for name, s in report.platform_seconds.items())
    print(f"wrote {report.path} (FMI {report.fmi_version}.0, GUID {report.guid}) in {report.seconds:.2f} s "
          f"(code generation {report.codegen_seconds:.2f} s, compilation {report.compile_seconds:.2f} s: {per})")


def _mission(args) -> int:
    from .system import build_mission

    if args.fmi_version != 2:
        print("alioth build-fmu: error: --mission builds FMI 2.0 systems only (fmpy's SSP and container support "
              "need FMI 2.0 components); drop --fmi-version 3")
        return 2
    output = Path(args.output or MISSION_OUTPUT)
    if output.suffix != ".ssp":
        print(f"alioth build-fmu: error: --mission -o {output}: expected a path ending in .ssp (the container FMU "
              "is written beside it as .fmu)")
        return 2
    ssp, container, notes = build_mission(output, args.plant_fmu, args.pilot_fmu)
    for note in notes:
        print(note)
    print(f"wrote {ssp} (SSP 1.0: plant, pilot, their connections, the mission's parameter values) and {container} "
          "(the same loop as one FMI 2.0 container FMU)")
    return 0


def _run(args) -> int:
    from .docs import update_docs
    from .package import BuildError, build_fmu

    if args.pilot and args.mission:
        print("alioth build-fmu: error: --pilot and --mission exclude each other")
        return 2
    if (args.plant_fmu or args.pilot_fmu) and not args.mission:
        print("alioth build-fmu: error: --plant-fmu and --pilot-fmu go with --mission")
        return 2
    if args.docs:
        update_docs(args.docs)
        print(f"updated the variable tables in {args.docs}")
    try:
        if args.mission:
            return _mission(args)
        if args.pilot:
            from .pilot import pilot_spec
            from .sampled_package import build_sampled_fmu

            output = args.output or PILOT_OUTPUTS[args.fmi_version]
            report = build_sampled_fmu(output, pilot_spec(), args.fmi_version,
                                       documentation=DOCS if DOCS.is_file() else None)
        else:
            output = args.output or DEFAULT_OUTPUTS[args.fmi_version]
            report = build_fmu(output, documentation=DOCS if DOCS.is_file() else None, fmi_version=args.fmi_version)
    except (BuildError, FileNotFoundError) as exc:
        print(f"alioth build-fmu: error: {exc}")
        return 1
    _report(report)
    return 0


def register(sub, name: str) -> None:
    """Add the ``build-fmu`` subcommand."""
    p = sub.add_parser(name, help="build the FMU (FMI 2.0 by default, or 3.0; model exchange and co-simulation, "
                                  "linux64 and win64 binaries), the pilot FMU, or the closed-loop mission")
    p.add_argument("-o", "--output", default=None, metavar="PATH",
                   help=f"the .fmu to write (default {DEFAULT_OUTPUTS[2]}, with --fmi-version 3 {DEFAULT_OUTPUTS[3]}; "
                        f"--pilot: {PILOT_OUTPUTS[2]}; --mission: the .ssp, default {MISSION_OUTPUT})")
    p.add_argument("--fmi-version", type=_version, default=2, metavar="{2,3}",
                   help="FMI version of the FMU: 2 (default) or 3")
    p.add_argument("--pilot", action="store_true",
                   help="build the pilot FMU: the standard mission's controller (co-simulation)")
    p.add_argument("--mission", action="store_true",
                   help="write the closed loop (plant and pilot) as an SSP 1.0 archive and as a container FMU")
    p.add_argument("--plant-fmu", default=None, metavar="PATH",
                   help="with --mission: the plant FMU to use (default: built now)")
    p.add_argument("--pilot-fmu", default=None, metavar="PATH",
                   help="with --mission: the pilot FMU to use (default: built now)")
    p.add_argument("--docs", metavar="MD", default=None,
                   help="also regenerate the variable tables in this Markdown file (e.g. docs/fmu.md)")
    p.set_defaults(func=_run)
