"""The gap engine (analysis/gap/plant/engine.py) in several threads at once: each thread calls
the compiled plant on its own buffers, so two diagnoses in one process (a fleet's fits, a user's
thread pool) get exactly what each gets alone."""

from __future__ import annotations

import threading

import numpy as np

from analysis.gap.plant.engine import Engine
from model.parameters import NAMES, Parameters


def _inputs(n, seed):
    rng = np.random.default_rng(seed)
    x = np.zeros((n, 18))
    x[:, 0:3] = rng.normal(0, 1, (n, 3))
    q = rng.normal(0, 1, (n, 4))
    x[:, 3:7] = q / np.linalg.norm(q, axis=1, keepdims=True)
    x[:, 7:13] = rng.normal(0, 0.5, (n, 6))
    x[:, 13:17] = rng.uniform(200, 600, (n, 4))
    x[:, 17] = rng.uniform(0, 1.5, n)
    u = np.column_stack([x[:, 13:17], x[:, 17]])
    medium = rng.integers(0, 3, n).astype(float)
    return x, u, medium


def test_threads_get_what_each_gets_alone():
    n = 9000  # more than two chunks: the buffers are refilled within a call
    jobs = []
    for k in range(4):
        x, u, m = _inputs(n, 7100 + k)
        p = np.asarray(Parameters().replace(m=0.6 + 0.05 * k).vector(), dtype=float)
        jobs.append((x, u, p, m))
    cols = [NAMES.index("m"), NAMES.index("K_0T")]
    alone = [Engine().acc_jac(*job, cols) for job in jobs]
    got = [None] * len(jobs)
    barrier = threading.Barrier(len(jobs))

    def run(i):
        eng = Engine()
        barrier.wait()
        for _ in range(3):  # the calls interleave
            got[i] = eng.acc_jac(*jobs[i], cols)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for (a0, j0), (a1, j1) in zip(alone, got):
        assert np.array_equal(a0, a1) and np.array_equal(j0, j1)
    # and the parameters differ enough that a shared buffer would show
    assert not np.array_equal(alone[0][0], alone[1][0])
