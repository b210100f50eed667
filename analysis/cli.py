"""The ``alioth`` command: one entry point, one subcommand per module.

Each subcommand lives in its own module, which provides ``register(subparsers)`` adding its
parser with ``set_defaults(func=...)``; ``func(args)`` returns the exit code. Modules are
imported only when their subcommand runs, so one subcommand's dependencies never slow down or
break another.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys

__all__ = ["main", "emit_json", "CliError"]

#: subcommand -> (module, one-line help)
SUBCOMMANDS = {
    "inspect": ("analysis.linear.inspect", "model quantities at a tilt angle (morphing, mass, damping, B)"),
    "build-fmu": ("fmu_build.cli", "build the FMI 2.0 FMU"),
    "trim": ("analysis.linear.cli", "trim point, linearisation and stability"),
    "stability": ("analysis.linear.cli", "trim and stability over a sweep of beta"),
    "report": ("analysis.linear.cli", "the trim and stability report (Markdown, HTML, PNG)"),
    "stta": ("analysis.linear.cli", "singular thrust tilt angles: closed forms, values, sign flips"),
    "synth": ("analysis.gap.cli", "a synthetic flight log of the standard mission"),
    "diagnose": ("analysis.gap.cli", "sim-to-real gap diagnosis of a flight log"),
    "fleet": ("analysis.gap.cli", "many flights of one vehicle diagnosed together"),
    "convert": ("analysis.gap.cli", "a PX4 ULog as the flight-log CSV, with the mapping used"),
    "sweep": ("analysis.sweep.cli", "Monte Carlo and parameter sweeps through the FMU"),
    "mission": ("analysis.mission.cli", "fly the standard mission through the FMU and plot it"),
}


class CliError(Exception):
    """A user error: printed as one line, exit code 2."""


def emit_json(obj, target: str | None) -> None:
    """Print ``obj`` as one JSON object, or write it to ``target`` if it is a path."""
    text = json.dumps(obj, indent=2, allow_nan=False)
    if target in (None, "-", ""):
        print(text)
    else:
        with open(target, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")


def _parser(argv):
    parser = argparse.ArgumentParser(prog="alioth", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    wanted = next((a for a in argv if not a.startswith("-")), None)
    for name, (module, help_) in SUBCOMMANDS.items():
        if name == wanted:
            mod = importlib.import_module(module)
            mod.register(sub, name)
        else:
            sub.add_parser(name, help=help_, add_help=False)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``alioth``; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = _parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except CliError as exc:
        print(f"alioth {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # library errors subclass ValueError and name the problem
        print(f"alioth {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
