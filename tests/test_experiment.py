"""Many runs in one process (simulate_many): threads give each run's recording bit for bit as
it comes alone, a part written in Python runs in them too (the loop takes the GIL for its
call), and Ctrl-C, or a run that raises, stops the runs under way and starts no other."""

from __future__ import annotations

import os
import signal
import threading
from dataclasses import replace

import numpy as np
import pytest
from conftest import ROOT
from test_parts import Damping  # W part d I, in Python

from prrr_pin.config import load_config
from prrr_pin.errors import InputError
from prrr_pin.experiment import Experiment, build, simulate_many
from prrr_pin.step.objective import Objective

ARRAYS = ("q", "qdot", "task_error", "status", "alpha", "iterations")


def experiment(name: str, duration: float = 0.5, **settings: float) -> Experiment:
    return build(load_config(ROOT / "configs" / f"{name}.yaml",
                             {"trajectory.duration": duration, **settings})[0])


def test_threads_give_each_run_as_it_comes_alone() -> None:
    """Four different runs (the drift QP, the prioritized method whose exact routes call
    scipy from the loop, the closed form with a Python term) on two threads: every array of
    each, its energy account included, equal to the same run alone, bit for bit."""
    damped = experiment("case2_energy")
    damped = replace(damped, objective=Objective([*damped.objective.terms, Damping(0.3)]))
    runs = [experiment("drift_corrected", **{"ik.wt": 300.0}), experiment("prioritized"),
            damped, experiment("drift_corrected", **{"ik.wt": 30.0})]
    together = simulate_many(runs, threads=2)
    for exp, rec in zip(runs, together, strict=True):
        alone = exp.run()
        assert rec is not None and not rec.interrupted
        for name in ARRAYS:
            assert np.array_equal(getattr(rec, name), getattr(alone, name)), name
        assert np.array_equal(rec.energy.torque, alone.energy.torque)
        assert np.array_equal(rec.energy.objective, alone.energy.objective)
    assert np.any(together[1].status == 4)  # the prioritized run took its exact route


def test_ctrl_c_stops_the_runs_under_way_and_starts_no_other() -> None:
    runs = [experiment("drift_corrected", duration=500.0) for _ in range(3)]  # 1 s a run
    timer = threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        recs = simulate_many(runs, threads=2)
    finally:
        timer.cancel()
    under_way, never = recs[:2], recs[2]
    assert never is None
    for rec in under_way:
        assert rec is not None and rec.interrupted
        assert 0 < rec.qdot.shape[0] < runs[0].config.trajectory.n_steps
        assert rec.energy is not None and rec.energy.torque.shape == rec.qdot.shape


def test_threads_are_a_count() -> None:
    with pytest.raises(InputError, match="threads: 0, at least 1"):
        simulate_many([], threads=0)


class Failing(Damping):
    """A term of your own whose computation fails at its first step."""

    def quadratic(self, state):
        raise RuntimeError("the term failed")


def test_a_run_that_raises_raises_from_simulate_many_and_starts_no_other(monkeypatch) -> None:
    """The first run's Python term raises: the exception comes out of simulate_many, and of
    the two threads none starts a run after it (the second thread's run was already under
    way: two of the four runs at most)."""
    base = experiment("case2_energy")
    failing = replace(base, objective=Objective([*base.objective.terms, Failing(0.3)]))
    runs = [failing, *(experiment("drift_corrected", duration=5.0) for _ in range(3))]
    started = []

    def counted(exp: Experiment):
        def run(on_progress=None):
            started.append(exp)
            return Experiment.run(exp, on_progress)
        return run

    for exp in runs:
        monkeypatch.setattr(exp, "run", counted(exp))
    with pytest.raises(RuntimeError, match="the term failed"):
        simulate_many(runs, threads=2)
    assert runs[0] in started and len(started) <= 2
