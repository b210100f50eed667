"""A raw ctypes binding of the FMI 3.0 library (statuses returned, never raised), with a
logger that records every message; the FMI 3.0 counterpart of conftest.RawFMU."""

from __future__ import annotations

import ctypes
from pathlib import Path

from conftest import doubles, vrs

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4

LOG = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
P, D, I, U, S, B = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_uint, ctypes.c_size_t, ctypes.c_bool
_PROTOTYPES = {
    "fmi3InstantiateModelExchange": (P, [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, B, B, P, P]),
    "fmi3InstantiateCoSimulation": (P, [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, B, B, B, B, P, S, P, P,
                                        P]),
    "fmi3FreeInstance": (None, [P]),
    "fmi3EnterInitializationMode": (I, [P, B, D, D, B, D]),
    "fmi3ExitInitializationMode": (I, [P]),
    "fmi3EnterEventMode": (I, [P]),
    "fmi3Terminate": (I, [P]),
    "fmi3Reset": (I, [P]),
    "fmi3GetFloat64": (I, [P, P, S, P, S]),
    "fmi3SetFloat64": (I, [P, P, S, P, S]),
    "fmi3GetInt32": (I, [P, P, S, P, S]),
    "fmi3SetInt32": (I, [P, P, S, P, S]),
    "fmi3GetBoolean": (I, [P, P, S, P, S]),
    "fmi3GetFMUState": (I, [P, P]),
    "fmi3SetFMUState": (I, [P, P]),
    "fmi3FreeFMUState": (I, [P, P]),
    "fmi3SerializedFMUStateSize": (I, [P, P, P]),
    "fmi3SerializeFMUState": (I, [P, P, P, S]),
    "fmi3DeserializeFMUState": (I, [P, P, S, P]),
    "fmi3GetDirectionalDerivative": (I, [P, P, S, P, S, P, S, P, S]),
    "fmi3GetAdjointDerivative": (I, [P, P, S, P, S, P, S, P, S]),
    "fmi3UpdateDiscreteStates": (I, [P, P, P, P, P, P, P]),
    "fmi3EnterContinuousTimeMode": (I, [P]),
    "fmi3CompletedIntegratorStep": (I, [P, B, P, P]),
    "fmi3SetTime": (I, [P, D]),
    "fmi3SetContinuousStates": (I, [P, P, S]),
    "fmi3GetContinuousStateDerivatives": (I, [P, P, S]),
    "fmi3GetEventIndicators": (I, [P, P, S]),
    "fmi3GetContinuousStates": (I, [P, P, S]),
    "fmi3GetNumberOfEventIndicators": (I, [P, P]),
    "fmi3GetNumberOfContinuousStates": (I, [P, P]),
    "fmi3EnterStepMode": (I, [P]),
    "fmi3DoStep": (I, [P, D, D, B, P, P, P, P]),
    "fmi3EnterConfigurationMode": (I, [P]),
}


class RawFMU3:
    """The FMI 3.0 library through ctypes; ``messages`` holds ``(status, category, message)``."""

    def __init__(self, lib: Path, token: str):
        self.f = ctypes.CDLL(str(lib))
        for name, (res, args) in _PROTOTYPES.items():
            fn = getattr(self.f, name)
            fn.restype = res
            fn.argtypes = args
        self.token = token
        self.messages: list[tuple[int, str, str]] = []
        self._log = LOG(self._record)

    def _record(self, env, status, category, message):
        self.messages.append((status, (category or b"").decode(), (message or b"").decode()))

    def last_error(self) -> str:
        errors = [m for s, _, m in self.messages if s >= DISCARD]
        return errors[-1] if errors else ""

    def co_simulation(self, event_mode: bool = False, early_return: bool = False, name: bytes = b"cs"):
        c = self.f.fmi3InstantiateCoSimulation(name, self.token.encode(), None, False, False, event_mode, early_return,
                                               None, 0, None, self._log, None)
        assert c, self.messages[-3:]
        return c

    def model_exchange(self, name: bytes = b"me"):
        c = self.f.fmi3InstantiateModelExchange(name, self.token.encode(), None, False, False, None, self._log)
        assert c, self.messages[-3:]
        return c

    def initialize(self, c, start: dict | None = None, vr: dict | None = None, tolerance: float | None = None):
        """Initialisation with start values by name (``vr``: value references by name)."""
        if start:
            for name, value in start.items():
                values = value if isinstance(value, (list, tuple)) else [value]
                assert self.f.fmi3SetFloat64(c, vrs([vr[name]]), 1, doubles(values), len(values)) == OK, \
                    self.messages[-2:]
        assert self.f.fmi3EnterInitializationMode(c, tolerance is not None, tolerance or 0.0, 0.0, False, 0.0) == OK
        assert self.f.fmi3ExitInitializationMode(c) == OK, self.messages[-2:]

    def get(self, c, refs, n=None):
        refs = list(refs)
        n = len(refs) if n is None else n
        out = doubles([0.0] * n)
        status = self.f.fmi3GetFloat64(c, vrs(refs), len(refs), out, n)
        assert status == OK, self.messages[-2:]
        return list(out)[:n]

    def set(self, c, refs, values):
        refs, values = list(refs), list(values)
        return self.f.fmi3SetFloat64(c, vrs(refs), len(refs), doubles(values), len(values))

    def do_step(self, c, t, h):
        """fmi3DoStep: (status, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime)."""
        ev, term, early, last = ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool(), ctypes.c_double()
        status = self.f.fmi3DoStep(c, t, h, True, ctypes.byref(ev), ctypes.byref(term), ctypes.byref(early),
                                   ctypes.byref(last))
        return status, ev.value, term.value, early.value, last.value

    def update_discrete_states(self, c):
        flags = [ctypes.c_bool() for _ in range(5)]
        t = ctypes.c_double()
        status = self.f.fmi3UpdateDiscreteStates(c, *(ctypes.byref(b) for b in flags), ctypes.byref(t))
        return (status, *(b.value for b in flags), t.value)
