"""The judgement once the causes are named: what keeps the verdict from ``explained``, and what
the user should know.

:func:`judge` says in the attribution's ``notes``: fitted values at or beyond the edge of their
plausible ranges (:func:`~.library.implausible`), a periodic remainder
(:func:`~.remainder.periodic_remainder`), a held-out simulation gap that shrinks by less than
:data:`~.attribution.EXPLAINED_SHRINK` (each of these keeps the verdict from ``explained``);
and the look-alikes of the causes (:func:`~.lookalikes.lookalikes`) and a switching band left
out (:class:`~analysis.gap.evidence.switching.SwitchingCheck`), reported.
"""

from __future__ import annotations

from ..evidence.evidence import Evidence
from .attribution import EXPLAINED_SHRINK, Attribution
from .library import implausible, plausible_ranges
from .lookalikes import lookalikes
from .remainder import periodic_remainder

__all__ = ["judge", "flag_implausible"]


def flag_implausible(att: Attribution, prep) -> list:
    """The causes' fitted values at or beyond the edge of their plausible ranges
    (:func:`~.library.plausible_ranges` of ``prep``), said in ``att.notes``."""
    flags = implausible(att.joint.params, plausible_ranges(prep)) if att.joint is not None else []
    if flags:
        att.notes.append("fitted at or beyond the edge of a plausible range: " + "; ".join(
            f"{f['name']} = {f['value']:.4g} (plausible {f['range'][0]:.4g}..{f['range'][1]:.4g}: {f['why']})"
            for f in flags))
    return flags


def judge(att: Attribution, ev: Evidence) -> tuple[list, list]:
    """What keeps a verdict from ``explained`` once the causes are named (``att.shrink`` the
    re-simulation of :class:`~.naming.Resimulator`), each said in ``notes``: fitted values beyond
    their plausible ranges, a periodic remainder, a held-out simulation gap that shrinks too
    little; and the look-alikes of the causes and the switching band, reported. Returns the
    implausible values and the look-alikes."""
    flags = flag_implausible(att, ev.prep)
    periodic = []
    if att.joint is not None:
        z_after = ev.res.z_used - ev.change(att.joint.params)
        periodic = periodic_remainder(ev, z_after, [(w["dof"], w["medium"]) for w in ev.where.where[:4]])
        for pk in periodic:
            att.notes.append(f"a periodic remainder at {pk['peak_hz']:.2f} Hz in {pk['dof']} ({pk['medium']}), "
                             f"{pk['level']:.0f} times the noise's spectrum: a forcing outside the library "
                             f"(waves, a vibration)")
    shrunk = att.shrink.gap()["shrink"]
    if att.verdict == "explained" and att.joint is not None and shrunk < EXPLAINED_SHRINK:
        att.notes.append(f"adding the causes shrinks the held-out simulation gap by {shrunk:.0%} only "
                         f"(explained needs {EXPLAINED_SHRINK:.0%}): a structured remainder the residual "
                         f"accelerations hide")
    if att.verdict == "explained" and (flags or periodic or shrunk < EXPLAINED_SHRINK):
        att.verdict = "partly_explained"
    alike = lookalikes(ev, att)
    for a in alike:
        att.notes.append(f"{a['name']} explains nearly as much as {a['of']} ({a['held_out_explained']:.0%} against "
                         f"{a['cause_held_out_explained']:.0%} of the held-out excess): {a['advice']}")
    switching = ev.switching
    if not switching.trusted and ev.prep.band is not None and ev.prep.band.any():  # the band left out
        att.notes.append(f"at the surface the flight fits another switching law better than the model's "
                         f"(best: {switching.best}): the {switching.intervals} intervals within a few millimetres "
                         f"of where the laws disagree are left out")
    return flags, alike
