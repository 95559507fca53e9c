"""The end effector kept above a floor: an inequality limit of your own, written in Python,
run inside the compiled step loop. The PRRR arm follows the paper's circle, whose lowest
part lies below the floor; the limit keeps the hand on the floor there.

    python examples/own_limit.py [--depth 1.5]

A limit that is linear in qd but not a box is an ``Inequality``: ``n_rows`` rows
``l <= C qd <= u`` from the step's kinematic state. Here one row, a velocity damper on the
hand's height z: the step may lower it by at most ``gain`` times its height above the floor,

    J_z qd >= -gain (z - floor) / dt

so z never passes below the floor (the drift-corrected QP meets the circle as closely as the
floor allows). The script runs it twice: built in Python, then as a ``{type: floor}`` entry of
an experiment's ``limits`` once its options class is registered (``prrr_pin.register``), the
way a config file uses it; the two runs are the same.
"""

from __future__ import annotations

import argparse
import time
from typing import Literal

import numpy as np

from prrr_pin import (
    ConfigError,
    DriftQP,
    FramePosition,
    Inequality,
    KinematicState,
    Kinetic,
    Limits,
    ModelError,
    Objective,
    PositionLimit,
    Potential,
    Robot,
    VelocityLimit,
    build,
    paper_circle,
    parse_config,
    prrr_urdf,
    register,
    simulate,
)
from prrr_pin.schema import PositiveFloat, Text
from prrr_pin.step.context import BuildContext
from prrr_pin.step.limits import LimitOptions

Z = 2  # the world's z among a frame's position rows


class Floor(Inequality):
    """The height of frame ``frame_id`` kept at or above ``height`` [m]."""

    n_rows = 1

    def __init__(self, frame_id: int, height: float, gain: float = 0.5):
        self.frame_id, self.height, self.gain = frame_id, height, gain
        self._low, self._high = np.empty(1), np.full(1, np.inf)

    def rows(self, state: KinematicState, qdot_previous: np.ndarray, dt: float):
        pose, J6 = state.frame(self.frame_id)
        self._low[0] = -self.gain * (pose.translation[Z] - self.height) / dt
        return J6[Z : Z + 1], self._low, self._high


class FloorOptions(LimitOptions):
    """The floor as an entry of an experiment's ``limits``."""

    type: Literal["floor"]
    frame: Text = "ee"
    """The frame kept above the floor."""
    below_start: PositiveFloat
    """How far below the frame's start the floor lies [m]."""

    def build(self, context: BuildContext, key: str) -> Floor:
        try:
            frame_id = context.robot.frame_id(self.frame)
        except ModelError as exc:
            raise ConfigError(f"{key}.frame: {exc}") from None
        start = context.start.frame(frame_id)[0].translation[Z]
        return Floor(frame_id, start - self.below_start)


def main() -> None:
    args = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    args.add_argument("--depth", type=float, default=1.5,
                      help="the floor below the start [m] (the circle reaches 2 m below)")
    depth = args.parse_args().depth

    arm = Robot.from_urdf(prrr_urdf())
    ee = arm.frame_id("ee")
    q0 = np.array([0.0, 0.5, -1.0, 0.8])
    start = KinematicState(arm).update(q0).frame(ee)[0].translation[[0, 2]].copy()
    task = FramePosition("ee", ee, [0, 2], paper_circle(start), gain=10.0, weight=300.0)
    objective = Objective([Kinetic(wk=1.0, metric="mass"), Potential(wp=0.5)])
    floor_height = start[1] - depth
    floor = Floor(ee, floor_height)
    limits = Limits([VelocityLimit(-arm.velocity_limit, arm.velocity_limit),
                     PositionLimit(arm.position_limits, arm.nv), floor], arm.nv)
    dt, n_steps = 1e-3, 6283  # one turn of the circle
    method = DriftQP(arm.nv, task.n_rows, limits.n_rows)
    begin = time.perf_counter()
    rec = simulate(arm, [task], objective, limits, method, q0, dt, n_steps)
    wall_us = (time.perf_counter() - begin) / n_steps * 1e6
    heights = np.array([arm.frame_pose(q, ee)[Z, 3] for q in rec.q])
    lowest_path = (start[1] + np.cos(rec.t) - 1.0).min()  # the circle's x_d(t), z row
    statuses = np.bincount(rec.status, minlength=4)
    print(f"floor at {floor_height:.6f} m, the circle dips to {lowest_path:.3f} m: the hand's "
          f"lowest height {heights.min():.6f} m")
    print(f"{n_steps} steps ({statuses[0]} solved, {statuses[3]} failed); largest tracking "
          f"error {np.abs(rec.task_error).max():.3f} m (on the floor)")
    print(f"{wall_us:.1f} us a step, the floor's Python call included")

    register("limits", FloorOptions)
    experiment = build(parse_config({
        "robot": {"urdf": str(prrr_urdf()), "q0": q0.tolist()},
        "ik": {"method": "drift_qp", "K": 10.0, "wt": 300.0},
        "objective": [{"type": "kinetic", "metric": "mass"}, {"type": "potential", "wp": 0.5}],
        "limits": [{"type": "velocity"}, {"type": "position"},
                   {"type": "floor", "below_start": depth}],
        "trajectory": {"type": "paper_circle", "dt": dt, "duration": n_steps * dt},
    }, "examples/own_limit.py"))
    same = np.array_equal(experiment.simulate().q, rec.q)
    print(f"as a limits entry of an experiment: {'the same' if same else 'another'} run")


if __name__ == "__main__":
    main()
