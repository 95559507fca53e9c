"""A path through waypoints: a trajectory of your own, run through prrr_pin's step loop and
energy account. A trajectory is any object with ``start`` and a vectorised ``sample(t)``; this
one moves the PRRR arm's end effector through four points, minimum-jerk on each segment.

    python examples/waypoints.py [--segment-time 1.5]
"""

from __future__ import annotations

import argparse

import numpy as np

from prrr_pin import (
    DriftQP,
    FramePosition,
    KinematicState,
    Kinetic,
    Limits,
    Objective,
    PositionLimit,
    Potential,
    Robot,
    VelocityLimit,
    account,
    energy_metrics,
    prrr_urdf,
    simulate,
)
from prrr_pin.step.trajectories import minimum_jerk


class Waypoints:
    """x_d(t) through ``points`` (K, m) [m], ``segment_time`` [s] per segment, each
    minimum-jerk (at rest at every point), held at the last."""

    def __init__(self, points: np.ndarray, segment_time: float):
        self.points, self.segment_time = np.asarray(points, dtype=float), segment_time
        self.start = self.points[0]

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = np.clip((t // self.segment_time).astype(int), 0, len(self.points) - 2)
        s, sdot = minimum_jerk(t - k * self.segment_time, self.segment_time)
        a, b = self.points[k], self.points[k + 1]
        return a + s[:, None] * (b - a), sdot[:, None] * (b - a)


def main() -> None:
    args = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    args.add_argument("--segment-time", type=float, default=1.5, help="[s] per segment")
    segment = args.parse_args().segment_time

    arm = Robot.from_urdf(prrr_urdf())
    ee = arm.frame_id("ee")
    q0 = np.array([0.0, 0.5, -1.0, 0.8])
    start = KinematicState(arm).update(q0).frame(ee)[0].translation[[0, 2]].copy()
    path = Waypoints(start + np.array([[0, 0], [0.5, 0.3], [0.8, -0.4], [0, 0]]), segment)
    task = FramePosition("ee", ee, [0, 2], path, gain=10.0, weight=300.0)  # rows x, z
    objective = Objective([Kinetic(wk=1.0, metric="mass"), Potential(wp=0.5)])
    limits = Limits([VelocityLimit(-arm.velocity_limit, arm.velocity_limit),
                     PositionLimit(arm.position_limits, arm.nv)], arm.nv)
    dt = 1e-3
    n_steps = round((len(path.points) - 1) * segment / dt)
    rec = simulate(arm, [task], objective, limits, DriftQP(arm.nv, 2), q0, dt, n_steps)
    rec.energy = account(arm, rec, objective, dt)

    for i, point in enumerate(path.points[1:], start=1):
        k = round(i * segment / dt)  # the sample at which the path arrives at the point
        print(f"waypoint {i} {point.round(3)}: reached within "
              f"{np.linalg.norm(rec.task_error[k]):.2g} m")
    energy = energy_metrics(rec, dt, arm.joint_names, arm.effort_limit)
    statuses = np.bincount(rec.status, minlength=4)
    print(f"{n_steps} steps ({statuses[0]} solved, {statuses[3]} failed); kinetic integral "
          f"{energy['kinetic_integral']:.3g} J s, positive work {energy['positive_work']:.3g} J")


if __name__ == "__main__":
    main()
