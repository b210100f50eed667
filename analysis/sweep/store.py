"""The output folder of a sweep: results written batch by batch, so a sweep resumes.

Layout of ``OUT/``::

    manifest.json          spec hash, FMU GUID, the canonical spec, and every finished part
    plan.parquet           every planned run: run, seed and the varied values
    parts/summary-NNNNNN.parquet      the summary rows of one batch
    trajectories/traj-NNNNNN.parquet  its trajectories (if the spec asks for them)
    summary.parquet        all summary rows, merged at the end, sorted by run
    report.md, report.html, plots/    the report (:mod:`analysis.sweep.report`)

A part is written to a hidden temporary file and renamed, then listed in the manifest (itself
replaced atomically): a sweep killed at any moment loses at most the batches in flight, and a
part not listed in the manifest is deleted when the folder is opened again. The manifest's spec
hash covers everything that determines a run's result (:meth:`SweepSpec.hash`); results of
another spec or another FMU are never reused.
"""

from __future__ import annotations

import json
import os
import shutil
from datetime import datetime, timezone
from pathlib import Path
from typing import Iterable

import pandas as pd

from .errors import StaleResultsError

__all__ = ["SweepStore", "ranges", "expand_ranges"]

MANIFEST = "manifest.json"


def ranges(indices: Iterable[int]) -> list[list[int]]:
    """Sorted indices as ``[[first, last], ...]`` (inclusive)."""
    out: list[list[int]] = []
    for i in sorted(set(int(i) for i in indices)):
        if out and i == out[-1][1] + 1:
            out[-1][1] = i
        else:
            out.append([i, i])
    return out


def expand_ranges(rs: Iterable[Iterable[int]]) -> list[int]:
    """The inverse of :func:`ranges`."""
    return [i for a, b in rs for i in range(a, b + 1)]


def _flat(d, prefix=""):
    if isinstance(d, dict):
        out = {}
        for k, v in d.items():
            out.update(_flat(v, f"{prefix}{k}."))
        return out
    return {prefix.rstrip("."): d}


def _writer(data):
    if isinstance(data, (bytes, bytearray)):
        return lambda p: p.write_bytes(data)
    return lambda p: data.to_parquet(p, index=False)


def _write_atomic(path: Path, write) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    write(tmp)
    os.replace(tmp, path)


class SweepStore:
    """The output folder of one sweep.

    Parameters
    ----------
    out : path
        The folder (created if missing).
    spec_hash : str
        :meth:`SweepSpec.hash` of the spec with the FMU's GUID.
    manifest_info : dict
        What else the manifest records (``name``, ``fmu_guid``, ``spec``: the canonical spec).
    restart : bool
        Discard results of another spec instead of refusing to run.

    Raises
    ------
    StaleResultsError
        If the folder holds results of another spec or FMU and ``restart`` is false.
    """

    def __init__(self, out: str | Path, spec_hash: str, manifest_info: dict, restart: bool = False):
        self.out = Path(out)
        self.hash = spec_hash
        path = self.out / MANIFEST
        old = json.loads(path.read_text()) if path.is_file() else None
        if old is not None and old.get("spec_hash") != spec_hash:
            if not restart:
                raise StaleResultsError(self._stale_message(old, manifest_info))
            self.clear()
            old = None
        if old is None:
            self.manifest = {"spec_hash": spec_hash, **manifest_info, "parts": []}
        else:
            self.manifest = old
        (self.out / "parts").mkdir(parents=True, exist_ok=True)
        (self.out / "trajectories").mkdir(exist_ok=True)
        self._drop_orphans()
        self._save()

    def _stale_message(self, old: dict, info: dict) -> str:
        a, b = _flat(old.get("spec", {})), _flat(info.get("spec", {}))
        changed = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        if old.get("fmu_guid") != info.get("fmu_guid"):
            changed.insert(0, f"the FMU (GUID {old.get('fmu_guid')} -> {info.get('fmu_guid')})")
        what = ", ".join(changed[:8]) + (", ..." if len(changed) > 8 else "") if changed else "the spec hash"
        return (f"{self.out} holds results of another spec or FMU ({len(old.get('parts', []))} part(s); changed: "
                f"{what}); they are not reused: pass --restart to discard them, or choose another --out")

    def clear(self) -> None:
        """Remove every result of the folder (parts, manifest, merged summary, report)."""
        for name in ("parts", "trajectories", "plots"):
            shutil.rmtree(self.out / name, ignore_errors=True)
        for name in (MANIFEST, "summary.parquet", "plan.parquet", "report.md", "report.html"):
            (self.out / name).unlink(missing_ok=True)

    def _drop_orphans(self) -> None:
        listed = {p["summary"] for p in self.manifest["parts"]} | {p["trajectories"] for p in self.manifest["parts"]}
        for folder in ("parts", "trajectories"):
            for f in (self.out / folder).iterdir():
                if f"{folder}/{f.name}" not in listed:
                    f.unlink()

    def _save(self) -> None:
        self.manifest["updated"] = datetime.now(timezone.utc).isoformat(timespec="seconds")
        text = json.dumps(self.manifest, indent=1)
        _write_atomic(self.out / MANIFEST, lambda p: p.write_text(text + "\n"))

    def done(self) -> set[int]:
        """Indices of the runs already stored."""
        return {i for p in self.manifest["parts"] for i in expand_ranges(p["runs"])}

    def write_plan(self, table: pd.DataFrame) -> None:
        """Store the plan (every run's seed and varied values)."""
        _write_atomic(self.out / "plan.parquet", lambda p: table.to_parquet(p, index=False))

    def write_part(self, runs: Iterable[int], summary: bytes | pd.DataFrame,
                   trajectories: bytes | pd.DataFrame | None = None, seconds: float = 0.0,
                   started: float | None = None) -> None:
        """Store one finished batch, then list it in the manifest.

        Parameters
        ----------
        runs : iterable of int
            The batch's run indices.
        summary, trajectories : bytes or DataFrame
            Parquet bytes (as workers send them) or frames.
        seconds, started : float
            The batch's wall time on its worker and when it started (Unix time), recorded.
        """
        pid = 1 + max((p["id"] for p in self.manifest["parts"]), default=0)
        s_name = f"parts/summary-{pid:06d}.parquet"
        _write_atomic(self.out / s_name, _writer(summary))
        t_name = None
        if trajectories is not None:
            t_name = f"trajectories/traj-{pid:06d}.parquet"
            _write_atomic(self.out / t_name, _writer(trajectories))
        self.manifest["parts"].append({"id": pid, "summary": s_name, "trajectories": t_name,
                                       "runs": ranges(runs), "seconds": round(seconds, 4),
                                       "started": None if started is None or started != started else round(started, 4)})
        self._save()

    def summary(self, n_runs: int | None = None) -> pd.DataFrame:
        """Every stored summary row (the latest per run), runs below ``n_runs``, sorted by run."""
        frames = [pd.read_parquet(self.out / p["summary"]) for p in self.manifest["parts"]]
        if not frames:
            return pd.DataFrame()
        df = pd.concat(frames, ignore_index=True).drop_duplicates("run", keep="last")
        if n_runs is not None:
            df = df[df["run"] < n_runs]
        return df.sort_values("run").reset_index(drop=True)

    def write_summary(self, df: pd.DataFrame) -> Path:
        path = self.out / "summary.parquet"
        _write_atomic(path, lambda p: df.to_parquet(p, index=False))
        return path

    def trajectories(self, runs: Iterable[int] | None = None) -> pd.DataFrame:
        """Stored trajectories (all, or of ``runs``), sorted by run and time."""
        wanted = None if runs is None else set(int(r) for r in runs)
        frames = []
        for p in self.manifest["parts"]:
            if p["trajectories"] is None:
                continue
            if wanted is not None and not wanted & set(expand_ranges(p["runs"])):
                continue
            df = pd.read_parquet(self.out / p["trajectories"])
            frames.append(df if wanted is None else df[df["run"].isin(wanted)])
        if not frames:
            return pd.DataFrame()
        return pd.concat(frames, ignore_index=True).sort_values(["run", "t"], kind="stable").reset_index(drop=True)
