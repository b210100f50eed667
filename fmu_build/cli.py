"""``alioth build-fmu [-o PATH]``: generate, compile and zip the FMU."""

from __future__ import annotations

from pathlib import Path

__all__ = ["register", "DEFAULT_OUTPUT"]

DEFAULT_OUTPUT = "build/MirsAlioth.fmu"
DOCS = Path(__file__).resolve().parent.parent / "docs" / "fmu.md"


def _run(args) -> int:
    from .docs import update_docs
    from .package import BuildError, build_fmu

    if args.docs:
        update_docs(args.docs)
        print(f"updated the variable table in {args.docs}")
    try:
        report = build_fmu(args.output, documentation=DOCS if DOCS.is_file() else None)
    except BuildError as exc:
        print(f"alioth build-fmu: error: {exc}")
        return 1
    print(f"wrote {report.path} (GUID {report.guid}) in {report.seconds:.2f} s "
          f"(code generation {report.codegen_seconds:.2f} s, compilation {report.compile_seconds:.2f} s)")
    return 0


def register(sub, name: str) -> None:
    """Add the ``build-fmu`` subcommand."""
    p = sub.add_parser(name, help="build the FMI 2.0 FMU (model exchange and co-simulation)")
    p.add_argument("-o", "--output", default=DEFAULT_OUTPUT, metavar="PATH",
                   help=f"the .fmu to write (default {DEFAULT_OUTPUT})")
    p.add_argument("--docs", metavar="MD", default=None,
                   help="also regenerate the variable table in this Markdown file (e.g. docs/fmu.md)")
    p.set_defaults(func=_run)
