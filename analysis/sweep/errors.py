"""The errors of the sweeps: each names the problem and where it is."""

from __future__ import annotations

from analysis.cluster import SchedulerError  # shared with alioth fleet

__all__ = ["SpecError", "StaleResultsError", "FmuMissingError", "SchedulerError"]


class SpecError(ValueError):
    """A sweep spec is invalid: an unknown name or key, an impossible value, a bad distribution.

    The message starts with the spec path of the problem (``parameters.m``,
    ``inputs.schedule[2].beta``, ``sweep.runs``...).
    """


class StaleResultsError(ValueError):
    """The output folder holds results of another spec (or another FMU): they are not reused."""


class FmuMissingError(ValueError):
    """The FMU to simulate does not exist or lacks a variable the spec uses."""
