"""Errors of the gap diagnosis: each names the problem, the row and the column where it lies.

All subclass :class:`ValueError` (``alioth`` prints them as one line and exits with 2).
"""

from __future__ import annotations

__all__ = [
    "LogError",
    "LogFormatError",
    "LogNotFoundError",
    "MissingColumnError",
    "NoSourceError",
    "ChannelError",
    "NonNumericError",
    "NonFiniteError",
    "TimeOrderError",
    "DegreesError",
    "SampleGapError",
    "SampleRateError",
    "ShortLogError",
    "MediumError",
    "RefusedLogError",
    "FrameError",
    "KinematicsError",
    "GravityError",
    "SurfaceError",
    "EffectNameError",
]


class LogError(ValueError):
    """A flight log cannot be used as it is."""


class LogNotFoundError(LogError):
    """The log file does not exist."""


class LogFormatError(LogError):
    """The file is not a CSV flight log or a PX4 ULog, or cannot be parsed."""


class MissingColumnError(LogError):
    """A required column of the flight log is missing."""


class NoSourceError(MissingColumnError):
    """A PX4 ULog has no usable source for a column (the message lists what was looked for)."""


class ChannelError(LogError):
    """An output channel given for a ULog (``--tilt-channel``) does not exist or holds no signal."""


class NonNumericError(LogError):
    """A cell of a numeric column is not a number."""


class NonFiniteError(LogError):
    """A value is NaN or infinite."""


class TimeOrderError(LogError):
    """Time does not increase strictly from one row to the next."""


class DegreesError(LogError):
    """Angles (or rates) look like degrees where radians are expected."""


class SampleGapError(LogError):
    """Two consecutive samples are further apart than the allowed gap."""


class SampleRateError(LogError):
    """The samples are too sparse for the diagnosis."""


class ShortLogError(LogError):
    """The log is too short to be diagnosed."""


class MediumError(LogError):
    """The medium (air, transition, water) of the samples cannot be derived."""


class RefusedLogError(LogError):
    """A well-formed log that cannot be right: its states contradict each other or gravity
    (:mod:`analysis.gap.checks.refusals`). ``check`` names the check, ``statistics`` its numbers."""

    check: str = ""
    statistics: dict = {}


class FrameError(RefusedLogError):
    """The log looks like it is in a wrong frame or sign convention (named: an altitude for the
    depth, East-North-Up, forward-left-up body axes, earth-frame velocities as body ones)."""


class KinematicsError(RefusedLogError):
    """Positions and velocities, or attitude and rates, do not agree (a unit scale, a wrong column)."""


class GravityError(RefusedLogError):
    """The vertical motion contradicts gravity and the thrust of the commanded motor speeds."""


class SurfaceError(RefusedLogError):
    """The surface the log states (a CSV's ``z = 0``, or ``--surface-z``) contradicts where its
    dynamics put the water surface (:func:`analysis.gap.log.surface.resolve_surface`)."""

    check = "surface"


class EffectNameError(ValueError):
    """An effect name is not one of the library's (or an extension's)."""
