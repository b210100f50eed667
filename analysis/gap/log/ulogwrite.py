"""A minimal PX4 ULog writer: any topics (nested types, arrays, several instances), parameters
and info, in the file format pyulog reads.

The ULog format (https://docs.px4.io/main/en/dev_log/ulog_file_format.html): a 16-byte header
(magic, version, start timestamp), a flag-bits message, then the definitions (``F`` formats,
``I`` info, ``P`` parameters) and the data section (``A`` subscriptions, ``D`` data messages,
in time order). Field names are given flattened as pyulog reports them: ``q[0]``,
``esc[3].esc_rpm``; an array field may also be given whole as a 2-D array under its name
(``q``). Fields not given are written as zeros.

Used by ``alioth synth --out LOG.ulg`` (:func:`analysis.gap.log.ulog.write_ulog`) and by the tests,
which write logs in the layouts of several PX4 generations.
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["ULogWriter", "FieldSpec"]

MAGIC = b"ULog\x01\x12\x35"
#: ULog field types and their numpy types (little-endian).
TYPES = {
    "int8_t": "<i1", "uint8_t": "<u1", "int16_t": "<i2", "uint16_t": "<u2", "int32_t": "<i4",
    "uint32_t": "<u4", "int64_t": "<i8", "uint64_t": "<u8", "float": "<f4", "double": "<f8",
    "bool": "<u1", "char": "<i1",
}
_FIELD = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")

#: A field: (type, name), the type ``float``, ``float[4]`` or a nested format's name.
FieldSpec = tuple


def _msg(kind: str, payload: bytes) -> bytes:
    return struct.pack("<HB", len(payload), ord(kind)) + payload


@dataclass
class _Topic:
    name: str
    multi_id: int
    timestamps: np.ndarray
    values: dict = field(default_factory=dict)


class ULogWriter:
    """Collect formats, topics, parameters and info; :meth:`write` the file.

    Examples
    --------
    >>> w = ULogWriter()
    >>> w.add_format("vehicle_attitude", [("uint64_t", "timestamp"), ("float[4]", "q")])
    >>> w.add_data("vehicle_attitude", t_us, {"q": quaternions})  # doctest: +SKIP
    >>> w.add_parameter("PWM_MAIN_MIN1", 1000)
    >>> w.write("log.ulg")  # doctest: +SKIP
    """

    def __init__(self, sys_name: str = "alioth"):
        self.formats: dict[str, list] = {}
        self.topics: list[_Topic] = []
        self.parameters: dict[str, int | float] = {}
        self.info: dict[str, str] = {"sys_name": sys_name}

    def add_format(self, name: str, fields) -> None:
        """Define a message format (a topic or a nested type): ``[(type, name), ...]``."""
        for ty, fname in fields:
            base = _FIELD.match(ty)
            if base is None or (base.group(1) not in TYPES and base.group(1) not in self.formats):
                raise ValueError(f"format {name!r}: field {fname!r} has unknown type {ty!r} "
                                 f"(define nested formats first)")
        self.formats[name] = list(fields)

    def add_data(self, name: str, timestamps_us, values: dict, multi_id: int = 0) -> None:
        """Samples of topic ``name`` (its format defined) at ``timestamps_us`` (us since boot)."""
        if name not in self.formats:
            raise ValueError(f"topic {name!r} has no format: call add_format first")
        ts = np.asarray(timestamps_us, dtype=np.uint64)
        self.topics.append(_Topic(name, int(multi_id), ts, dict(values)))

    def add_parameter(self, name: str, value: int | float) -> None:
        """An initial parameter value (``int`` is written as ``int32_t``, else ``float``)."""
        self.parameters[name] = value

    def _flat(self, name: str, prefix: str = "") -> list[tuple[str, str]]:
        """Flattened ``(field name, numpy type)`` of a format, as pyulog names them."""
        out = []
        for ty, fname in self.formats[name]:
            m = _FIELD.match(ty)
            base, size = m.group(1), m.group(2)
            names = [f"{prefix}{fname}[{i}]" for i in range(int(size))] if size else [prefix + fname]
            for n in names:
                if base in TYPES:
                    out.append((n, TYPES[base]))
                else:
                    out.extend(self._flat(base, n + "."))
        return out

    def _records(self, msg_id: int, topic: _Topic) -> tuple[np.ndarray, np.ndarray]:
        """The data messages of one topic as rows of bytes, and their timestamps."""
        flat = self._flat(topic.name)
        n = len(topic.timestamps)
        dtype = np.dtype([("_size", "<u2"), ("_type", "<u1"), ("_id", "<u2")] + flat)
        rec = np.zeros(n, dtype=dtype)
        rec["_size"] = dtype.itemsize - 3
        rec["_type"] = ord("D")
        rec["_id"] = msg_id
        names = {f for f, _ in flat}
        for key, value in topic.values.items():
            arr = np.asarray(value)
            if key in names:
                rec[key] = arr.reshape(n)
                continue
            parts = [f for f in names if f.startswith(key + "[") and f.endswith("]") and "." not in f[len(key):]]
            if not parts or arr.ndim != 2 or arr.shape[1] > len(parts):
                raise ValueError(f"topic {topic.name!r} has no field {key!r} of that shape")
            for i in range(arr.shape[1]):
                rec[f"{key}[{i}]"] = arr[:, i]
        if "timestamp" in names:
            rec["timestamp"] = topic.timestamps
        rows = rec.view(np.uint8).reshape(n, dtype.itemsize)
        return rows, topic.timestamps

    def write(self, path) -> None:
        """Write the ULog file."""
        start = int(min((int(t.timestamps[0]) for t in self.topics if len(t.timestamps)), default=0))
        out = bytearray(MAGIC + bytes([1]) + struct.pack("<Q", start))
        out += _msg("B", bytes(16) + bytes(24))
        for name, fields in self.formats.items():
            spec = f"{name}:" + "".join(f"{ty} {fn};" for ty, fn in fields)
            out += _msg("F", spec.encode())
        for key, value in self.info.items():
            k = f"char[{len(value)}] {key}".encode()
            out += _msg("I", bytes([len(k)]) + k + value.encode())
        for key, value in self.parameters.items():
            if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
                k, v = f"int32_t {key}".encode(), struct.pack("<i", int(value))
            else:
                k, v = f"float {key}".encode(), struct.pack("<f", float(value))
            out += _msg("P", bytes([len(k)]) + k + v)
        rows, stamps, order = [], [], []
        for msg_id, topic in enumerate(self.topics):
            out += _msg("A", struct.pack("<BH", topic.multi_id, msg_id) + topic.name.encode())
            r, ts = self._records(msg_id, topic)
            rows.append(r)
            stamps.append(ts.astype(np.int64))
            order.append(np.full(len(ts), msg_id))
        if rows:
            ts = np.concatenate(stamps)
            which = np.concatenate(order)
            index = np.concatenate([np.arange(len(s)) for s in stamps])
            for j in np.lexsort((which, ts)):
                out += rows[which[j]][index[j]].tobytes()
        Path(path).write_bytes(bytes(out))
