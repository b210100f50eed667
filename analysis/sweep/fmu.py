"""The FMU on a worker: unzipped once per process, one instance per thread, reset between runs.

:func:`session` returns this thread's :class:`FmuSession` for an FMU (given as its bytes, so a
worker on another machine needs no shared file system). The archive is unzipped once per
process; each thread (a Dask worker may run several) gets its own co-simulation instance,
reused for every run with ``fmi2Reset`` in between. After a failed run the instance is freed
and the next run gets a fresh one.

The FMU's log messages are captured, not printed, and the last ones are attached to the message
of a failed run. fmpy formats the FMU's variadic log calls in a C proxy that forwards to one
Python logger per process; here that logger finds the session of a message by the
``componentEnvironment`` each instance was given (messages of instances made elsewhere in the
process are printed, as fmpy does).
"""

from __future__ import annotations

import atexit
import hashlib
import io
import itertools
import shutil
import tempfile
import threading
import zipfile
from ctypes import byref

from fmpy import calloc, free, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from .errors import FmuMissingError

__all__ = ["FmuSession", "session", "fmu_identity"]

_LABELS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
_LOCK = threading.Lock()
_UNZIPPED: dict[str, str] = {}  # sha -> folder, per process
_LOCAL = threading.local()  # .sessions: sha -> FmuSession, per thread
_BY_ENV: dict[int, "FmuSession"] = {}
_ENV_IDS = itertools.count(1)


def fmu_identity(data: bytes) -> tuple[str, str]:
    """``(guid, sha256)`` of an FMU archive given as bytes."""
    try:
        md = read_model_description(io.BytesIO(data))
    except (zipfile.BadZipFile, KeyError) as exc:
        raise FmuMissingError(f"not an FMU (a zip archive with modelDescription.xml): {exc}") from None
    return md.guid, hashlib.sha256(data).hexdigest()


def _log(env, instance, status, category, message) -> None:
    text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
    label = _LABELS[status] if 0 <= status < len(_LABELS) else str(status)
    sess = _BY_ENV.get(env or 0)
    if sess is None:
        print(f"[{label.upper()}] {text}")
        return
    sess.messages.append(f"[{label}] {text}")
    del sess.messages[:-20]


_LOGGER = fmi2CallbackLoggerTYPE(_log)  # one per process: the C proxy keeps a single target


def _unzip(data: bytes, sha: str) -> str:
    with _LOCK:
        folder = _UNZIPPED.get(sha)
        if folder is None:
            folder = tempfile.mkdtemp(prefix="alioth-sweep-fmu-")
            atexit.register(shutil.rmtree, folder, True)
            with zipfile.ZipFile(io.BytesIO(data)) as zf:
                zf.extractall(folder)
            _UNZIPPED[sha] = folder
        return folder


class FmuSession:
    """One co-simulation instance of an unzipped FMU, for one thread.

    Parameters
    ----------
    folder : str
        The unzipped FMU.
    """

    def __init__(self, folder: str):
        md = read_model_description(folder)
        if md.coSimulation is None:
            raise FmuMissingError("the FMU has no co-simulation interface")
        self._dir = folder
        self.guid = md.guid
        self._identifier = md.coSimulation.modelIdentifier
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.starts = {v.name: float(v.start) for v in md.modelVariables
                       if v.causality == "input" and v.start is not None}
        self.messages: list[str] = []
        self._env = next(_ENV_IDS)
        _BY_ENV[self._env] = self
        cb = fmi2CallbackFunctions()
        cb.logger = _LOGGER
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        cb.componentEnvironment = self._env
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(cb))  # formats the variadic message in C, then calls _LOGGER
        except Exception:  # noqa: BLE001 - without the proxy the raw format string is logged
            pass
        self._callbacks = cb
        self._slave: FMU2Slave | None = None

    def slave(self) -> FMU2Slave:
        """The instance, reset and ready for ``setupExperiment`` (instantiated on first use)."""
        self.messages.clear()
        if self._slave is None:
            s = FMU2Slave(guid=self.guid, unzipDirectory=self._dir, modelIdentifier=self._identifier,
                          instanceName=f"sweep{self._env}")
            s.instantiate(callbacks=self._callbacks)
            self._slave = s
        else:
            self._slave.reset()
        return self._slave

    def discard(self) -> None:
        """Free the instance (after a failure): the next run gets a new one."""
        if self._slave is not None:
            try:
                self._slave.fmi2FreeInstance(self._slave.component)
            except Exception:  # noqa: BLE001 - a broken instance is dropped either way
                pass
        self._slave = None


def session(data: bytes, sha: str) -> FmuSession:
    """This thread's session for the FMU with digest ``sha`` (created on first use)."""
    sessions = getattr(_LOCAL, "sessions", None)
    if sessions is None:
        sessions = _LOCAL.sessions = {}
    s = sessions.get(sha)
    if s is None:
        s = sessions[sha] = FmuSession(_unzip(data, sha))
    return s
