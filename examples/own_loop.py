"""Your own control loop: prrr_pin's drift-corrected QP as the inverse kinematics of a
controller running at a fixed rate, chasing a target whose position arrives each tick (here a
point circling the PRRR arm's workspace, as a camera or a joystick would report it).

    python examples/own_loop.py [--rate 200] [--duration 3]

Each tick reads the target and asks the compiled core for one step: the kinematic state at
q, the step problem (task, energy objective, velocity and position limits) and its solve; the
joint velocity would go to the drives, and here it is integrated. Every part is built once,
before the loop (prrr_pin.pipeline).
"""

from __future__ import annotations

import argparse
import time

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
    Status,
    VelocityLimit,
    pipeline,
    prrr_urdf,
)


class MovingTarget:
    """A trajectory that is wherever the loop last put it: x_d (x, z) [m], xd_d [m/s]."""

    def __init__(self, start: np.ndarray):
        self.start = start
        self.point, self.velocity = start.copy(), np.zeros_like(start)

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.tile(self.point, (len(t), 1)), np.tile(self.velocity, (len(t), 1))


def main() -> None:
    args = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    args.add_argument("--rate", type=float, default=200.0, help="control rate [Hz]")
    args.add_argument("--duration", type=float, default=3.0, help="how long to run [s]")
    options = args.parse_args()
    dt = 1.0 / options.rate

    arm = Robot.from_urdf(prrr_urdf())
    ee = arm.frame_id("ee")
    q = np.array([0.0, 0.5, -1.0, 0.8])
    state = KinematicState(arm).update(q)
    start = state.frame(ee)[0].translation[[0, 2]].copy()
    target = MovingTarget(start)
    # e = x - x_d; drift_qp asks J qd = xd_d - K e with weight 300 against the energy
    task = FramePosition("ee", ee, [0, 2], target, gain=10.0, weight=300.0)
    objective = Objective([Kinetic(wk=1.0, metric="mass"), Potential(wp=0.5)])
    limits = Limits([VelocityLimit(-arm.velocity_limit, arm.velocity_limit),
                     PositionLimit(arm.position_limits, arm.nv)], arm.nv)
    method = DriftQP(arm.nv, task.n_rows)
    core = pipeline(arm, [task], objective, limits, method)  # the parts, built once

    def step(q: np.ndarray, qdot: np.ndarray, t: float) -> tuple[np.ndarray, float]:
        """(the joint velocity for this tick [rad/s, m/s], the task error [m])."""
        core.set_reference(0, target.point[None], target.velocity[None])
        result = core.step(q, qdot, dt, 0)
        if result.status == Status.FAILED:
            raise SystemExit(f"t = {t:.3f} s: no joint velocity within the limits")
        return result.qdot.copy(), float(np.linalg.norm(core.task_error))  # result is reused

    qdot = np.zeros(arm.nv)  # at rest

    errors, step_us, late = [], [], 0
    t0 = time.perf_counter()
    for tick in range(round(options.duration * options.rate)):
        t = tick * dt
        # the target of this tick: 0.3 m around the start, once every 4 s
        phase = 2 * np.pi * t / 4.0
        target.point = start + 0.3 * np.array([np.cos(phase) - 1.0, np.sin(phase)])
        target.velocity = 0.3 * 2 * np.pi / 4.0 * np.array([-np.sin(phase), np.cos(phase)])

        begin = time.perf_counter()
        qdot, error = step(q, qdot, t)
        step_us.append((time.perf_counter() - begin) * 1e6)
        q = arm.integrate(q, qdot, dt)  # on a robot: send qdot to the drives instead
        errors.append(error)

        wait = t0 + (tick + 1) * dt - time.perf_counter()
        if wait > 0:
            time.sleep(wait)
        else:
            late += 1

    ticks = len(errors)
    print(f"{ticks} ticks at {options.rate:g} Hz: {late} late; step (state, problem, solve) "
          f"median {np.median(step_us):.0f} us, max {np.max(step_us):.0f} us")
    print(f"tracking error: max {max(errors):.3g} m, last {errors[-1]:.3g} m")


if __name__ == "__main__":
    main()
