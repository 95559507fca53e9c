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
from prrr_pin.errors import ConfigError, InputError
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


RECORDED = (*ARRAYS, "x", "x_des", "orientation_error")


def assert_same_run(a: Experiment, b: Experiment) -> None:
    """Two experiments' runs equal bit for bit: every array, the energy account's and the
    clearance's included, and their notes."""
    assert a.notes == b.notes
    ra, rb = a.run(), b.run()
    for name in RECORDED:
        assert np.array_equal(getattr(ra, name), getattr(rb, name)), name
    assert np.array_equal(ra.energy.torque, rb.energy.torque)
    assert np.array_equal(ra.energy.objective, rb.energy.objective)
    assert (ra.clearance is None) == (rb.clearance is None)
    if ra.clearance is not None:
        assert np.array_equal(ra.clearance.least_distance, rb.clearance.least_distance)
    assert (ra.contacts is None) == (rb.contacts is None)
    if ra.contacts is not None:
        assert np.array_equal(ra.contacts.contact_force, rb.contacts.contact_force)


def configured(name: str, **settings: object):
    return load_config(ROOT / "configs" / f"{name}.yaml", settings)[0]


@pytest.mark.parametrize(("name", "duration"), [
    ("drift_corrected", 0.5), ("panda_box", 0.3), ("solo12_squat", 0.3), ("prioritized", 0.5),
])
def test_a_build_reusing_another_takes_the_parts_built_from_the_same_inputs(name, duration
                                                                           ) -> None:
    """A point built reusing another's parts, its task weight changed: the robot, the
    context, the terms, the limits and the method taken as they are, the tasks (whose
    weight changed) built anew, and its run equal to the same config built alone, bit for
    bit (the collision limit's clearance and the contacts' forces included)."""
    timing = {"trajectory.duration": duration}
    earlier = build(configured(name, **timing))
    config = configured(name, **timing, **{"ik.wt": 77.0})
    later, alone = build(config, reusing=earlier), build(config)
    assert later.robot is earlier.robot and later.q0 is not earlier.q0
    assert later.objective.terms == earlier.objective.terms
    assert later.limits.limits == earlier.limits.limits and later.method is earlier.method
    assert all(a is not b for a, b in zip(later.tasks, earlier.tasks, strict=True))
    assert [task.weight for task in later.tasks] == [77.0] * len(later.tasks)
    assert_same_run(later, alone)


def test_another_trajectory_or_start_builds_every_part_anew() -> None:
    """A build on another trajectory takes the robot and its start alone; on another q0, the
    robot is loaded again; either runs as it does built alone."""
    timing = {"trajectory.duration": 0.4}
    earlier = build(configured("drift_corrected", **timing))
    for settings in ({"trajectory.duration": 0.3}, {"robot.q0": [0.1, 0.5, -1.0, 0.8]}):
        config = configured("drift_corrected", **(timing | settings))
        later = build(config, reusing=earlier)
        moved = "robot.q0" in settings
        assert (later.robot is earlier.robot) is not moved
        parts = (*later.tasks, *later.objective.terms, *later.limits.limits, later.method)
        old = (*earlier.tasks, *earlier.objective.terms, *earlier.limits.limits,
               earlier.method)
        assert not any(a is b for a, b in zip(parts, old, strict=True))
        assert_same_run(later, build(config))


def test_a_build_reusing_another_checks_what_changed() -> None:
    """What a setting makes wrong is refused as in a build alone, reusing or not."""
    earlier = build(configured("drift_corrected"))
    config = configured("drift_corrected", **{"ik.K": 3000.0})
    with pytest.raises(ConfigError, match=r"ik\.K: 3000 with trajectory\.dt 0\.001"):
        build(config, reusing=earlier)
