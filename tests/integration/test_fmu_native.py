"""C harnesses against the FMU's library: a randomised call sequence and instantiate/free cycles
under valgrind (memcheck), for the FMI 2.0 FMU (stress.c) and the FMI 3.0 one (stress3.c), the
command delay on in part of them, and four threads against four serial runs."""

from __future__ import annotations

import shutil
import subprocess

import pytest
from conftest import HARNESS, compile_c, link_fmu

VALGRIND = ["valgrind", "-q", "--error-exitcode=99", "--leak-check=full", "--show-leak-kinds=all",
            "--errors-for-leak-kinds=definite,indirect,possible"]


@pytest.fixture(scope="module")
def stress(fmu_dir, fmu_lib, tmp_path_factory):
    out = tmp_path_factory.mktemp("harness") / "stress"
    return compile_c([HARNESS / "stress.c"], out, fmu_dir / "sources", link_fmu(fmu_lib), flags=("-O1", "-g"))


@pytest.fixture(scope="module")
def stress3(fmu3_dir, fmu3_lib, tmp_path_factory):
    out = tmp_path_factory.mktemp("harness3") / "stress3"
    return compile_c([HARNESS / "stress3.c"], out, fmu3_dir / "sources", link_fmu(fmu3_lib), flags=("-O1", "-g"))


def test_valgrind_is_available():
    assert shutil.which("valgrind"), "valgrind is required (.ci/run installs it)"


@pytest.mark.parametrize("seed", [1, 2])
def test_random_call_sequence_under_valgrind(stress, seed):
    # 12,000 random calls each (valid and invalid, any order, both interfaces): no invalid
    # access, no uninitialised read, no leak; every Error/Discard logged (checked by the harness)
    proc = subprocess.run([*VALGRIND, str(stress), "random", "12000", str(seed)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "12000 calls" in proc.stdout and "0 failed checks" in proc.stdout
    ok = int(proc.stdout.split("OK ")[1].split(",")[0])
    assert ok > 1000  # the sequence gets past the errors: it reaches running states
    other = int(proc.stdout.split("failed checks, ")[1].split()[0])
    assert other > 20  # effects switched on by random parameters: the plant variant runs too
    delayed = int(proc.stdout.split("variants > 0, ")[1].split()[0])
    assert delayed > 200  # and the command delay (delay_s) on: the history of the inputs runs


def test_thousand_instantiate_free_cycles_leak_nothing(stress):
    proc = subprocess.run([*VALGRIND, str(stress), "cycles", "1000"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "cycles: 1000 (250 with an input delay)" in proc.stdout  # states with a history of the inputs


def test_four_threads_equal_four_serial_runs(fmu_dir, fmu_lib, tmp_path):
    exe = compile_c([HARNESS / "threads.c"], tmp_path / "threads", fmu_dir / "sources", [*link_fmu(fmu_lib), "-pthread"])
    proc = subprocess.run([str(exe), "3000"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.startswith("identical")
    switches = int(proc.stdout.split(",")[1].split()[0])
    assert switches > 0  # the runs cross the surface


@pytest.mark.parametrize("seed", [1, 2])
def test_fmi3_random_call_sequence_under_valgrind(stress3, seed):
    # the same for FMI 3.0: both interfaces, co-simulation with and without event mode and
    # early return, arrays with right and wrong value counts, FMU states, absent features
    proc = subprocess.run([*VALGRIND, str(stress3), "random", "12000", str(seed)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "12000 calls" in proc.stdout and "0 failed checks" in proc.stdout
    ok = int(proc.stdout.split("OK ")[1].split(",")[0])
    assert ok > 1000  # the sequence gets past the errors (which terminate FMI 3.0 instances)
    early = int(proc.stdout.split("failed checks, ")[1].split()[0])
    events = int(proc.stdout.split("early returns, ")[1].split()[0])
    assert early > 5 and events > 10  # co-simulation events: reported, and returned early at
    delayed = int(proc.stdout.split("events reported, ")[1].split()[0])
    assert delayed > 200  # the command delay on


def test_fmi3_thousand_instantiate_free_cycles_leak_nothing(stress3):
    proc = subprocess.run([*VALGRIND, str(stress3), "cycles", "1000"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "cycles: 1000 (334 with an input delay)" in proc.stdout
