"""``alioth diagnose LOG --fmu-out PATH``: the calibrated model as an FMU.

The FMU is the standard one (:func:`fmu_build.spec.default_spec`) rebuilt with other default
parameter values: the nominal parameters of the diagnosis (Table I with any ``--param``
overrides) plus the accepted causes' fitted parameters (the JSON's ``model.params``, the
all-training joint fit), so that the FMU's own defaults switch the causes on. Its
``modelDescription.xml`` records where they came from: the log's name, its SHA-256, the date,
the causes, in the model's ``description`` and in each changed parameter's.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
from dataclasses import dataclass
from pathlib import Path

from model.parameters import TABLE

__all__ = ["CalibratedFMU", "calibrated_values", "provenance_of", "write_calibrated_fmu", "build_calibrated",
           "sha256_of", "values_of"]


@dataclass(frozen=True)
class CalibratedFMU:
    """What :func:`write_calibrated_fmu` wrote.

    Attributes
    ----------
    path : Path
    guid : str
    params : dict
        The defaults that differ from Table I.
    provenance : str
    """

    path: Path
    guid: str
    params: dict
    provenance: str

    def to_json(self) -> dict:
        return {"path": str(self.path), "guid": self.guid, "params": self.params, "provenance": self.provenance}


def values_of(P) -> dict:
    """Parameter name -> value of ``P`` (a Parameters), for those that differ from Table I."""
    return {p.name: float(P[p.name]) for p in TABLE if float(P[p.name]) != float(p.value)}


def calibrated_values(diagnosis) -> dict:
    """Parameter name -> default of the calibrated FMU, for those that differ from Table I."""
    return values_of(diagnosis.params.replace(**diagnosis.fitted_parameters()))


def sha256_of(path) -> str:
    """SHA-256 of a file (hex)."""
    return _sha256(Path(path))


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def provenance_of(diagnosis, log_path, date: _dt.datetime | None = None) -> str:
    """One line: the log (name, SHA-256), the date, the verdict and the causes."""
    path = Path(log_path)
    when = (date or _dt.datetime.now(_dt.timezone.utc)).strftime("%Y-%m-%dT%H:%M:%SZ")
    causes = ", ".join(diagnosis.causes) or "none accepted"
    return (f"calibrated by alioth diagnose on {path.name} (sha256 {_sha256(path)}) at {when}: "
            f"verdict {diagnosis.verdict}, causes {causes}")


def write_calibrated_fmu(diagnosis, out, log_path, date: _dt.datetime | None = None) -> CalibratedFMU:
    """Build the calibrated FMU of a diagnosis (see the module docstring).

    Parameters
    ----------
    diagnosis : analysis.gap.diagnose.Diagnosis
    out : path
        The ``.fmu`` to write.
    log_path : path
        The log diagnosed (its name and hash go into the FMU).
    date : datetime, optional
        Default: now (UTC).
    """
    return build_calibrated(out, calibrated_values(diagnosis), provenance_of(diagnosis, log_path, date))


def build_calibrated(out, values: dict, text: str) -> CalibratedFMU:
    """The standard FMU rebuilt with the defaults ``values`` (name -> value), ``text`` recorded as
    where they came from (the model's and each changed parameter's description).

    Raises
    ------
    ValueError
        If the folder of ``out`` does not exist.
    """
    from fmu_build.cli import DOCS
    from fmu_build.defaults import with_defaults
    from fmu_build.package import build_fmu
    from fmu_build.spec import default_spec

    out = Path(out)
    if out.parent and not out.parent.exists():
        raise ValueError(f"--fmu-out: folder {str(out.parent)!r} does not exist")
    report = build_fmu(out, spec=with_defaults(default_spec(), values, text),
                       documentation=DOCS if DOCS.is_file() else None)
    return CalibratedFMU(report.path, report.guid, dict(values), text)
