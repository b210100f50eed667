"""Judge a diagnosis JSON against a case's expected answer (the whole answer, not its first part).

:func:`judge` returns ``(grade, problems)``:

- ``right``: every part of the answer holds: refused for ``refuse``; ``no_gap`` and no cause for
  ``none``; no cause and, if expected, the leading ``remainder`` entry naming the dependence for
  ``outside``; for causes: exactly the expected set, the leading ``where`` entry in one of the
  expected media, every physical equivalent within its tolerance, and the held-out simulation
  gap shrunk by at least :data:`MIN_SHRINK`;
- ``partial``: some of the expected causes named and no other, or all of them with a part of the
  answer off (``problems`` says which);
- ``honest``: no cause named, where one was expected (the verdict says it does not know);
- ``wrong``: a cause named that is not the truth, a gap missed or invented, a log refused that
  is right or accepted that is wrong.
"""

from __future__ import annotations

__all__ = ["MIN_SHRINK", "judge", "GRADES"]

#: Least held-out simulation shrink of a right answer with causes.
MIN_SHRINK = 0.5
GRADES = ("right", "partial", "honest", "wrong")


def _params_problems(expect, result) -> list[str]:
    fitted = (result.get("model") or {}).get("params") or {}
    out = []
    for name, value, tol in expect.params:
        got = fitted.get(name)
        if got is None or abs(got - value) > tol * abs(value):
            out.append(f"{name} = {got} (physics: {value:.4g} +- {tol:.0%})")
    return out


def judge(expect, result: dict) -> tuple[str, list[str]]:
    """Grade ``result`` (a diagnosis JSON, or ``{"refused": True, ...}``) against ``expect``
    (a :class:`tests.foreign.catalogue.Expect`)."""
    refused = bool(result.get("refused"))
    if expect.kind == "refuse":
        return ("right", []) if refused else ("wrong", [f"not refused: {result.get('verdict')}"])
    if refused:
        return "wrong", [f"refused: {result.get('message', '')}"]
    causes = set(result.get("causes") or [])
    verdict = result.get("verdict")
    if expect.kind == "none":
        if causes:
            return "wrong", [f"causes {sorted(causes)} on a flight without an effect"]
        return ("right", []) if verdict == "no_gap" else ("honest", [f"verdict {verdict}"])
    if expect.kind == "outside":
        if causes:
            return "wrong", [f"library causes {sorted(causes)} on an effect outside the library"]
        problems = [] if verdict != "no_gap" else ["the gap is missed (no_gap)"]
        if expect.dependence:
            rem = result.get("remainder") or []
            lead = rem[0].get("dependence") if rem else None
            if lead != expect.dependence:
                problems.append(f"remainder leads with {lead!r}, physics: {expect.dependence!r}")
        return ("right" if not problems else "honest"), problems
    # expected causes
    if not causes:
        return ("honest" if verdict in ("unexplained", "partly_explained") else "wrong"), [f"verdict {verdict}, no cause"]
    extra = causes - expect.causes
    if extra:
        return "wrong", [f"causes {sorted(causes)}, physics: {sorted(expect.causes)}"]
    problems = []
    if causes != expect.causes:
        problems.append(f"missed {sorted(expect.causes - causes)}")
    where = result.get("where") or []
    if expect.media and (not where or where[0].get("medium") not in expect.media):
        problems.append(f"where leads with {where[0] if where else None}, physics: {sorted(expect.media)}")
    problems += _params_problems(expect, result)
    shrink = (result.get("gap") or {}).get("shrink")
    if shrink is None or shrink < MIN_SHRINK:
        problems.append(f"shrink {shrink} (needs {MIN_SHRINK})")
    return ("right" if not problems else "partial"), problems
