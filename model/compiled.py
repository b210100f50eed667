"""Compiled fast paths of CasADi Functions for Python loops (simulation, diagnosis).

A CasADi ``Function`` called from Python spends most of its time converting arguments (about
90 us a call here, whatever the Function does). :func:`compiled` generates C for the
Function, compiles it once with the system C compiler into a cache folder (keyed by a hash of
the generated source, so an unchanged model is never recompiled), loads it with
``casadi.external`` and calls it through CasADi's buffer interface on preallocated numpy arrays:
a few microseconds a call. Without a C compiler it falls back to the interpreted Function.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

__all__ = ["compiled", "FastFunction", "cache_dir"]


def cache_dir() -> Path:
    """Where compiled Functions are kept: ``$ALIOTH_CACHE`` or ``~/.cache/mirs-alioth``."""
    root = os.environ.get("ALIOTH_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "mirs-alioth")
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


class FastFunction:
    """Call a CasADi Function on numpy arrays through its buffer interface.

    Parameters
    ----------
    function : casadi.Function
        Dense inputs and outputs.

    Notes
    -----
    ``ff(*args)`` copies the arguments into the input buffers, evaluates, and returns the
    outputs (views of internal buffers: copy them to keep them past the next call).
    Not thread-safe: one instance per thread.
    """

    def __init__(self, function: ca.Function):
        self.function = function
        self._in = [np.zeros(function.sparsity_in(i).numel()) for i in range(function.n_in())]
        self._out = [np.zeros(function.sparsity_out(i).numel()) for i in range(function.n_out())]
        self._buf, self._trigger = function.buffer()
        for i, a in enumerate(self._in):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate(self._out):
            self._buf.set_res(i, memoryview(a))

    def __call__(self, *args):
        for buf, a in zip(self._in, args):
            buf[:] = a
        self._trigger()
        return self._out[0] if len(self._out) == 1 else tuple(self._out)


def _compile(function: ca.Function) -> ca.Function:
    cc = shutil.which(os.environ.get("CC", "gcc")) or shutil.which("cc")
    if cc is None:
        return function
    with tempfile.TemporaryDirectory() as tmp:
        name = f"{function.name()}.c"
        gen = ca.CodeGenerator(name)
        gen.add(function)
        gen.generate(tmp + os.sep)
        source = Path(tmp, name).read_bytes()
        digest = hashlib.sha256(source + ca.__version__.encode()).hexdigest()[:16]
        lib = cache_dir() / f"{function.name()}_{digest}.so"
        if not lib.exists():
            part = lib.with_suffix(f".{os.getpid()}.tmp")
            subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", str(part), str(Path(tmp, name)), "-lm"],
                           check=True, capture_output=True)
            os.replace(part, lib)  # atomic: concurrent processes never see half a library
    return ca.external(function.name(), str(lib))


_CACHE: dict[str, ca.Function] = {}


def compiled(function: ca.Function) -> FastFunction:
    """A :class:`FastFunction` of ``function`` compiled to C (cached on disk and in memory)."""
    key = function.serialize()
    if key not in _CACHE:
        _CACHE[key] = _compile(function)
    return FastFunction(_CACHE[key])
