"""The re-simulation of held-out windows: many windows at once are the windows one by one."""

from __future__ import annotations

import numpy as np

from analysis.gap.causes.shrink import Window, simulate_window, simulate_windows
from analysis.gap.evidence.prepare import prepare
from analysis.mission.simulate import Simulator
from model.parameters import Parameters


def test_windows_simulated_together_are_the_windows_simulated_alone():
    """Bit for bit, with other plants per window, perturbed starts, and windows across the
    surface (the crossings located by each window's own simulator)."""
    from analysis.gap.log.synth import synth

    prep = prepare(synth((), seed=3, duration=40.0).log)
    plants = [Parameters(), Parameters().replace(tau_m_air=0.04, tau_m_water=0.12, Q_max_water=0.025),
              Parameters().replace(X_uu=6.0, tau_servo=0.2, delay_s=0.02)]
    rng = np.random.default_rng(5)
    switches = np.flatnonzero(prep.medium[1:] != prep.medium[:-1])
    assert len(switches), "the mission crosses the surface"
    starts = [int(k) for k in rng.integers(0, prep.n - 120, 12)] + [max(int(k) - 20, 0) for k in switches[:6]]
    jobs = []
    for i, start in enumerate(starts):
        P = plants[i % 3]
        perturb = rng.normal(0, 0.01, 12) if i % 2 else None
        inputs = (*prep.actual_inputs(P), prep.commands_of(P))
        jobs.append((Simulator(P, "plant_rhs"), P, Window(start, 30 + 7 * (i % 11), 0, 0), inputs, perturb))
    together = simulate_windows(prep, jobs)
    for job, got in zip(jobs, together):
        assert np.array_equal(got, simulate_window(prep, *job), equal_nan=True)
