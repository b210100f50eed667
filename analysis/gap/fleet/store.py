"""The folder where a fleet keeps what it has done, so that an interrupted fleet resumes.

Layout of ``STORE/`` (by default ``OUT.parts/`` beside the fleet's JSON ``OUT``)::

    flights/KEY.json      one flight's outcome: the JSON of alioth diagnose, or its refusal
    fleet/DIGEST.json     the fleet's own diagnosis (vehicle, changes) of one set of flights

A flight's ``KEY`` is its log's SHA-256 and the options it was diagnosed with
(:attr:`~.flight.FlightJob.key`); a fleet's ``DIGEST`` covers its flights' keys in order and the
fleet's options. A part is written to a hidden temporary file and renamed: a fleet killed at any
moment loses at most the flights in flight; the same command again diagnoses only the flights
not stored (like ``alioth sweep``, whose store :mod:`analysis.sweep.store` this follows), and a
fleet whose flights and options are unchanged is not fitted again. A flight that failed with an
error (not a refusal) is not stored: it is tried again.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path

__all__ = ["FleetStore", "fleet_digest"]


def fleet_digest(keys: list, options_digest: str) -> str:
    """The digest of a fleet: its flights' keys in order and the fleet's options."""
    return hashlib.sha256(("|".join(keys) + "#" + options_digest).encode()).hexdigest()[:24]


def _write_atomic(path: Path, obj) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(obj, allow_nan=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)


class FleetStore:
    """The store folder of a fleet.

    Parameters
    ----------
    root : path
        The folder (created if missing).
    restart : bool
        Forget everything stored first.
    """

    def __init__(self, root, restart: bool = False):
        self.root = Path(root)
        if restart:
            shutil.rmtree(self.root / "flights", ignore_errors=True)
            shutil.rmtree(self.root / "fleet", ignore_errors=True)
        for sub in ("flights", "fleet"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
            for stale in (self.root / sub).glob(".*.tmp"):
                stale.unlink()

    def _get(self, sub: str, key: str) -> dict | None:
        path = self.root / sub / f"{key}.json"
        return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None

    def _put(self, sub: str, key: str, obj: dict) -> Path:
        path = self.root / sub / f"{key}.json"
        _write_atomic(path, obj)
        return path

    def flight(self, key: str) -> dict | None:
        """The stored outcome of flight ``key``, or None."""
        return self._get("flights", key)

    def put_flight(self, key: str, obj: dict) -> Path:
        return self._put("flights", key, obj)

    def fleet(self, digest: str) -> dict | None:
        """The stored diagnosis of the fleet ``digest``, or None."""
        return self._get("fleet", digest)

    def put_fleet(self, digest: str, obj: dict) -> Path:
        return self._put("fleet", digest, obj)
