"""FMU states: 0-10 s in one run equals 0-5 s, serialise, a new instance (or another process),
deserialise, 5-10 s, to the last bit; corrupt bytes are rejected."""

from __future__ import annotations

import ctypes
import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from conftest import CS, ME, doubles, vrs

from model.effects import TRUTH

DT = 0.01
OUT = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "t_switch", "solver.n_rhs")


def schedule(k: int) -> list[float]:
    """Inputs of step k: thrust changes every second (the run crosses the surface)."""
    w = [0.0, 900.0, 500.0, 1200.0, 300.0, 800.0, 0.0, 1000.0, 600.0, 400.0][int(k * DT) % 10]
    return [w, w * 1.01, w * 0.99, w, 0.6 if (k // 150) % 2 else -0.6]


def run(raw, c, vr, k0, k1):
    inputs = [vr[f"omega[{i}]"] for i in range(1, 5)] + [vr["beta"]]
    out = []
    for k in range(k0, k1):
        assert raw.f.fmi2SetReal(c, vrs(inputs), 5, doubles(schedule(k))) == 0
        assert raw.f.fmi2DoStep(c, k * DT, DT, 1) == 0, raw.last_error()
        out.append(raw.get_real(c, [vr[n] for n in OUT]))
    return np.array(out)


def serialize(raw, c) -> bytes:
    state = ctypes.c_void_p()
    assert raw.f.fmi2GetFMUstate(c, ctypes.byref(state)) == 0
    size = ctypes.c_size_t()
    assert raw.f.fmi2SerializedFMUstateSize(c, state, ctypes.byref(size)) == 0
    buf = (ctypes.c_char * size.value)()
    assert raw.f.fmi2SerializeFMUstate(c, state, buf, size.value) == 0
    assert raw.f.fmi2FreeFMUstate(c, ctypes.byref(state)) == 0 and not state
    return bytes(buf)


def restore(raw, c, data: bytes) -> int:
    buf = (ctypes.c_char * len(data)).from_buffer_copy(data)
    state = ctypes.c_void_p()
    status = raw.f.fmi2DeSerializeFMUstate(c, buf, len(data), ctypes.byref(state))
    if status != 0:
        return status
    status = raw.f.fmi2SetFMUstate(c, state)
    assert raw.f.fmi2FreeFMUstate(c, ctypes.byref(state)) == 0
    return status


@pytest.mark.parametrize("effect", [None, "motor_lag", "partial_submersion", "command_delay"])
def test_serialised_state_continues_bit_identically_in_a_new_instance(raw, vr, effect):
    # with an effect on, the restored instance re-selects the plant from the restored parameters
    start = {"z_start": -0.4, "phi_start": 0.05, **(TRUTH[effect] if effect else {})}
    a = raw.initialized(CS, start, vr)
    full = run(raw, a, vr, 0, 1000)
    b = raw.initialized(CS, start, vr)
    first = run(raw, b, vr, 0, 500)
    data = serialize(raw, b)
    raw.f.fmi2FreeInstance(b)
    fresh = raw.instantiate(CS)  # never initialised: everything comes from the bytes
    assert restore(raw, fresh, data) == 0
    second = run(raw, fresh, vr, 500, 1000)
    both = np.vstack([first, second])
    assert np.array_equal(both.view(np.uint64), full.view(np.uint64))  # bit for bit
    assert len(set(full[:, OUT.index("t_switch")])) > 2  # the run crossed the surface
    for c in (a, fresh):
        raw.f.fmi2FreeInstance(c)


def test_serialised_state_continues_in_another_process(raw, vr, fmu_lib, model_description, tmp_path):
    start = {"z_start": -0.4}
    a = raw.initialized(CS, start, vr)
    full = run(raw, a, vr, 0, 600)
    b = raw.initialized(CS, start, vr)
    run(raw, b, vr, 0, 300)
    (tmp_path / "state.bin").write_bytes(serialize(raw, b))
    script = textwrap.dedent(f"""
        import json, sys
        sys.path.insert(0, {str(__import__('pathlib').Path(__file__).parent)!r})
        import numpy as np
        from conftest import RawFMU, CS
        from test_fmu_state import restore, run
        raw = RawFMU({str(fmu_lib)!r}, {model_description.guid!r})
        vr = json.loads({json.dumps(vr)!r})
        c = raw.instantiate(CS)
        assert restore(raw, c, open({str(tmp_path / 'state.bin')!r}, 'rb').read()) == 0
        out = run(raw, c, vr, 300, 600)
        print(json.dumps(out.view(np.uint64).tolist()))
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    other = np.array(json.loads(proc.stdout), dtype=np.uint64)
    assert np.array_equal(other, full[300:].view(np.uint64))
    for c in (a, b):
        raw.f.fmi2FreeInstance(c)


def test_get_and_set_state_rewinds(raw, vr):
    c = raw.initialized(CS, {"z_start": -0.4}, vr)
    run(raw, c, vr, 0, 100)
    state = ctypes.c_void_p()
    assert raw.f.fmi2GetFMUstate(c, ctypes.byref(state)) == 0
    once = run(raw, c, vr, 100, 200)
    assert raw.f.fmi2SetFMUstate(c, state) == 0
    again = run(raw, c, vr, 100, 200)
    assert np.array_equal(once, again)
    assert raw.f.fmi2GetFMUstate(c, ctypes.byref(state)) == 0  # reuse the allocation
    assert raw.f.fmi2FreeFMUstate(c, ctypes.byref(state)) == 0
    raw.f.fmi2FreeInstance(c)


def test_corrupt_or_foreign_bytes_are_rejected(raw, vr):
    c = raw.initialized(CS, {"z_start": -0.4}, vr)
    run(raw, c, vr, 0, 50)
    data = serialize(raw, c)
    cases = {
        "marker": 0, "version": 8, "byte order": 12, "layout": 20, "size": 24, "type": 28, "state": 32,
        "payload": len(data) // 2, "checksum": len(data) - 3,
    }
    for what, pos in cases.items():
        bad = bytearray(data)
        bad[pos] ^= 0x5A
        fresh = raw.instantiate(CS)
        assert restore(raw, fresh, bytes(bad)) == 3, what  # fmi2Error
        message = raw.last_error()
        assert "fmi2DeSerializeFMUstate" in message and any(
            word in message for word in ("marker", "version", "GUID", "checksum", "expected")), (what, message)
        raw.f.fmi2FreeInstance(fresh)
    for cut in (data[:-1], data + b"\0", b""):
        fresh = raw.instantiate(CS)
        assert restore(raw, fresh, cut) == 3 and "size" in raw.last_error()
        raw.f.fmi2FreeInstance(fresh)
    me = raw.instantiate(ME)
    assert restore(raw, me, data) == 3 and "ModelExchange instance" in raw.last_error()
    raw.f.fmi2FreeInstance(me)
    raw.f.fmi2FreeInstance(c)
