"""The reference outputs of the diagnosis: the seed-88 table of the project's own world and the
seed-9005 foreign-world table, every JSON kept, to compare two versions of the code with
:mod:`tools.same_json`.

    python tools/reference.py --work WORK --out OUT [--root ROOT] [--own] [--foreign]

Own world (``--own``): for each E of :data:`OWN_CASES` (none, every effect of
``model.effects.EFFECTS``, and the combinations below), ``alioth synth --effect E --seed 88
--out WORK/own/E.csv`` (``--repeat 2`` for the effects of :data:`REPEAT_2`), then ``alioth
diagnose WORK/own/E.csv --json WORK/own/E.json``. Foreign world (``--foreign``): ``python -m
tests.foreign.table --seed 9005 --out WORK/foreign`` (every case's log and JSON). Without
either flag, both (in parallel). The files are then copied to ``OUT``.

The JSON names its log by its path, so two runs compare exactly only if they used the same
``WORK``: run the versions one after the other with the same ``WORK`` and different ``OUT``.
``ROOT`` is the checkout whose code runs (default: this one): every command runs as
``python -c ...`` from there with the same interpreter, so a second checkout (e.g. ``git
archive`` of another commit) runs with this venv.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

SEED_OWN, SEED_FOREIGN = 88, 9005
#: Effects logged with the mission flown twice (their surface crossings are rare).
REPEAT_2 = ("surface_thrust_loss", "surface_switching")
COMBINATIONS = ("surface_waves", "quadratic_damping,motor_lag", "air_drag,servo_lag",
                "partial_submersion,surface_waves")
_ALIOTH = "import sys; from analysis.cli import main; sys.exit(main(sys.argv[1:]))"


def own_cases(root: Path) -> list[str]:
    """none, every effect of the library (read from the code under test), the combinations."""
    code = "from model.effects import EFFECTS; print(','.join(EFFECTS))"
    effects = subprocess.run([sys.executable, "-c", code], cwd=root, check=True, capture_output=True,
                             text=True).stdout.strip().split(",")
    return ["none", *effects, *COMBINATIONS]


def _run(args, root: Path, log) -> None:
    t0 = time.perf_counter()
    proc = subprocess.run(args, cwd=root, capture_output=True, text=True)
    log.write(f"{time.perf_counter() - t0:7.1f} s  exit {proc.returncode}  {' '.join(args[3:] if args[1] == '-c' else args[1:])}\n")
    log.flush()
    if proc.returncode != 0:
        log.write(proc.stderr[-3000:] + "\n")


def run_own(root: Path, work: Path, log) -> None:
    d = work / "own"
    d.mkdir(parents=True, exist_ok=True)
    for e in own_cases(root):
        csv = d / f"{e}.csv"
        synth = ["synth", "--effect", e, "--seed", str(SEED_OWN), "--out", str(csv)]
        if e in REPEAT_2:
            synth += ["--repeat", "2"]
        _run([sys.executable, "-c", _ALIOTH, *synth], root, log)
        _run([sys.executable, "-c", _ALIOTH, "diagnose", str(csv), "--json", str(d / f"{e}.json")], root, log)


def run_foreign(root: Path, work: Path, log) -> None:
    d = work / "foreign"
    d.mkdir(parents=True, exist_ok=True)
    _run([sys.executable, "-m", "tests.foreign.table", "--seed", str(SEED_FOREIGN), "--out", str(d),
          "--json", str(work / "foreign_rows.json")], root, log)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python tools/reference.py", description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, required=True, help="where the logs and JSONs are written (fixed path)")
    ap.add_argument("--out", type=Path, required=True, help="where they are copied to")
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parents[1],
                    help="the checkout whose code runs (default: this one)")
    ap.add_argument("--own", action="store_true")
    ap.add_argument("--foreign", action="store_true")
    a = ap.parse_args(argv)
    both = not (a.own or a.foreign)
    for sub in ("own", "foreign"):
        if (a.work / sub).exists():
            shutil.rmtree(a.work / sub)
    a.work.mkdir(parents=True, exist_ok=True)
    a.out.mkdir(parents=True, exist_ok=True)
    jobs = []
    with open(a.out / "commands.log", "w") as log, ThreadPoolExecutor(2) as pool:
        log.write(f"root {a.root.resolve()}  python {sys.executable}\n")
        if a.own or both:
            jobs.append(pool.submit(run_own, a.root, a.work, log))
        if a.foreign or both:
            jobs.append(pool.submit(run_foreign, a.root, a.work, log))
        for j in jobs:
            j.result()
    for sub in ("own", "foreign"):
        if (a.work / sub).exists():
            shutil.copytree(a.work / sub, a.out / sub, dirs_exist_ok=True)
    if (a.work / "foreign_rows.json").exists():
        shutil.copy(a.work / "foreign_rows.json", a.out / "foreign_rows.json")
    print(f"reference: wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
