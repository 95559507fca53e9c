"""Contacts: frames held where they start as hard rows of the step, against yourdfpy's
kinematics and scipy's rotations; and the shipped squat, whose four feet stay put while its
centre of mass follows its reference."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from conftest import ROOT
from oracles import center_of_mass, frame_pose, load_robot
from scipy.spatial.transform import Rotation

from prrr_pin.config import load_config
from prrr_pin.experiment import Experiment, build
from prrr_pin.step.context import BuildContext
from prrr_pin.step.limits.contact import ContactLimitOptions
from prrr_pin.step.recording import Recording
from prrr_pin.step.state import KinematicState
from prrr_pin.step.trajectories.line import LineOptions

FEET = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
H = 1e-6


def contact_rows(orientation: bool, q0: np.ndarray, q: np.ndarray, gain: float = 50.0):
    robot = load_robot("solo12")
    context = BuildContext(robot.model, q0, KinematicState(robot.model).update(q0),
                           LineOptions(type="line", goal=[0.0], move_time=1.0))
    options = ContactLimitOptions(type="contact", frames=FEET[:2], orientation=orientation,
                                  K=gain)
    limit = options.build(context, "limits[0]")
    state = KinematicState(robot.model).update(q)
    return limit.rows(state, np.zeros(robot.model.nv), 1e-3)


def drift(q0: np.ndarray, q: np.ndarray, orientation: bool) -> np.ndarray:
    """Each held foot's drift from its pose at q0 by yourdfpy: its position, and with
    ``orientation`` the rotation vector of R_0^T R (scipy)."""
    robot = load_robot("solo12")
    out = []
    for foot in FEET[:2]:
        start, now = frame_pose(robot, q0, foot), frame_pose(robot, q, foot)
        out.append(now[:3, 3] - start[:3, 3])
        if orientation:
            out.append(Rotation.from_matrix(start[:3, :3].T @ now[:3, :3]).as_rotvec())
    return np.concatenate(out)


@pytest.mark.parametrize("orientation", [False, True])
def test_the_rows_are_the_feets_drift_and_its_derivative(orientation: bool) -> None:
    """l = u = -K e with e a foot's drift from its start pose, and C = de/dq by central
    differences along each velocity row (a free-flyer base's in its own frame)."""
    robot = load_robot("solo12")
    rng = np.random.default_rng(5)
    q0 = robot.random_q(rng)
    q = robot.moved(q0, 0.05 * rng.normal(size=robot.model.nv))
    C, lower, upper = (np.array(a) for a in contact_rows(orientation, q0, q))
    np.testing.assert_array_equal(lower, upper)
    np.testing.assert_allclose(lower, -50.0 * drift(q0, q, orientation), atol=1e-9)
    numeric = np.column_stack([
        (drift(q0, robot.moved(q, H * d), orientation)
         - drift(q0, robot.moved(q, -H * d), orientation)) / (2 * H)
        for d in np.eye(robot.model.nv)
    ])
    np.testing.assert_allclose(C, numeric, atol=1e-6)


@cache
def shipped(stem: str) -> tuple[Experiment, Recording]:
    exp = build(load_config(ROOT / "configs" / f"{stem}.yaml")[0])
    return exp, exp.run()


def squat() -> tuple[Experiment, Recording]:
    return shipped("solo12_squat")


def test_the_squat_holds_its_feet_and_tracks_its_centre_of_mass() -> None:
    """Over the shipped squat, by yourdfpy: no foot drifts 1e-6 m from where it stood, and the
    centre of mass stays within 1 mm of its reference (docs: the potential term's sag)."""
    exp, rec = squat()
    robot = load_robot("solo12")
    steps = np.arange(0, rec.t.size, 40)
    start = np.array([frame_pose(robot, rec.q[0], foot)[:3, 3] for foot in FEET])
    feet = np.array([[frame_pose(robot, rec.q[k], foot)[:3, 3] for foot in FEET]
                     for k in steps])
    assert np.abs(feet - start).max() < 1e-6
    np.testing.assert_allclose(rec.contacts.contact_drift[steps],
                               np.linalg.norm(feet - start, axis=2), atol=1e-12)
    assert rec.contacts.contact_turn.shape == (rec.t.size, 0)  # point feet: no orientation
    com = np.array([center_of_mass(robot, rec.q[k]) for k in steps])
    reference = exp.tasks[0].reference(rec.t[steps])[0]
    assert np.linalg.norm(com - reference, axis=1).max() < 1e-3
    assert np.ptp(com[:, 2]) == pytest.approx(0.05, abs=1e-3)  # it does squat
    assert np.ptp(rec.q[:, 2]) > 0.04  # and its base goes down with it
    summary = exp.config.limits[2]
    assert summary.type == "base_velocity"
    assert np.abs(rec.qdot[:, :3]).max() <= summary.linear + 1e-9
    assert np.abs(rec.qdot[:, 3:6]).max() <= summary.angular + 1e-9


def test_the_sway_holds_its_flat_feet_and_tracks_its_tasks() -> None:
    """Over the shipped Talos sway, by yourdfpy and scipy: no sole moves 1e-6 m or turns
    1e-6 rad from where it stood; the centre of mass sways 4 cm within 1.5 mm of its own
    reference, the hand stays within 1.5 mm of the run's circle."""
    exp, rec = shipped("talos_sway")
    robot = load_robot("talos")
    soles = exp.contacts.names
    steps = np.arange(0, rec.t.size, 40)
    start = [frame_pose(robot, rec.q[0], sole) for sole in soles]
    for k in steps:
        for i, (sole, held) in enumerate(zip(soles, start, strict=True)):
            now = frame_pose(robot, rec.q[k], sole)
            drift = np.linalg.norm(now[:3, 3] - held[:3, 3])
            turn = Rotation.from_matrix(held[:3, :3].T @ now[:3, :3]).magnitude()
            assert drift < 1e-6 and turn < 1e-6
            # the recorded drift and turn: the same, to the rounding of small angles
            assert rec.contacts.contact_drift[k, i] == pytest.approx(drift, abs=1e-12)
            assert rec.contacts.contact_turn[k, i] == pytest.approx(turn, abs=1e-9)
    com = np.array([center_of_mass(robot, rec.q[k]) for k in steps])
    reference = exp.tasks[0].reference(rec.t[steps])[0]
    assert np.linalg.norm(com - reference, axis=1).max() < 1.5e-3
    assert np.ptp(com[:, 1]) == pytest.approx(0.04, abs=2e-3)
    hand = np.array([frame_pose(robot, rec.q[k], exp.tasks[2].frame)[:3, 3] for k in steps])
    circle = exp.tasks[2].reference(rec.t[steps])[0]
    assert np.linalg.norm(hand - circle, axis=1).max() < 1.5e-3
