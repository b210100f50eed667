"""Judging a diagnosis against the answer physics expects of it.

Judgements:

- ``right``: the whole answer. Causes expected: exactly those causes (verdict ``explained`` or
  ``partly_explained``); ``none``: verdict ``no_gap``, no cause; ``outside``: no cause and
  verdict ``unexplained``; ``refuse``: refused (exit code 2).
- ``partial``: causes expected, and every cause named is one of them, but some are missing.
- ``honest``: causes expected, none named, verdict ``unexplained``.
- ``wrong``: a cause named that is not the truth, or a wrong verdict (``no_gap`` on a real gap,
  a gap where there is none, a refusal of a sound log, a wrong frame accepted), or the
  diagnosis failed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Outcome", "judge", "JUDGEMENTS"]

JUDGEMENTS = ("right", "partial", "honest", "wrong")


@dataclass
class Outcome:
    """What the diagnosis said about one log.

    Attributes
    ----------
    refused : bool
        Exit code 2.
    verdict : str or None
        ``no_gap``, ``explained``, ``partly_explained``, ``unexplained``; None if refused or failed.
    causes : list of str
    shrink : float or None
    dependence : str or None
        The first ``remainder`` entry's dependence, if any.
    where : str or None
        The medium of the first ``where`` entry, if any.
    message : str
        The refusal's line, or the failure.
    failed : bool
        The diagnosis raised, or exited with a code other than 0 and 2.
    """

    refused: bool = False
    verdict: str | None = None
    causes: list = field(default_factory=list)
    shrink: float | None = None
    dependence: str | None = None
    where: str | None = None
    message: str = ""
    failed: bool = False

    @classmethod
    def from_json(cls, d: dict) -> "Outcome":
        """The outcome of a diagnosis JSON (CONTRACTS' keys)."""
        rem = d.get("remainder") or []
        where = d.get("where") or []
        gap = d.get("gap") or {}
        return cls(verdict=d.get("verdict"), causes=list(d.get("causes") or []), shrink=gap.get("shrink"),
                   dependence=rem[0].get("dependence") if rem else None,
                   where=where[0].get("medium") if where else None)


def judge(expected, outcome: Outcome) -> str:
    """``right``, ``partial``, ``honest`` or ``wrong`` (see the module docstring).

    Parameters
    ----------
    expected : set of str, or ``"none"``, ``"outside"``, ``"refuse"``
    outcome : Outcome
    """
    if outcome.failed:
        return "wrong"
    if expected == "refuse":
        return "right" if outcome.refused else "wrong"
    if outcome.refused:
        return "wrong"
    named = set(outcome.causes)
    if expected == "none":
        return "right" if outcome.verdict == "no_gap" and not named else "wrong"
    if expected == "outside":
        return "right" if outcome.verdict == "unexplained" and not named else "wrong"
    truth = set(expected)
    if not truth:
        raise ValueError("an expected set of causes must not be empty (use 'none')")
    if not named:
        return "honest" if outcome.verdict == "unexplained" else "wrong"
    if not named <= truth or outcome.verdict not in ("explained", "partly_explained"):
        return "wrong"
    return "right" if named == truth else "partial"
