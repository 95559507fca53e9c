"""Another robot: a Panda from example-robot-data, its fingers locked, tracing a vertical
circle with its hand while holding the hand's orientation (a pose task, two stacked tasks).
The experiment is built in Python, as a dictionary validated like a YAML file, and written
where ``prrr-pin replay OUT`` can show it.

    python examples/panda_pose.py [--out results/panda_pose]
"""

from __future__ import annotations

import argparse

from prrr_pin import parse_config, run_experiment

EXPERIMENT = {
    "name": "Panda: a vertical circle, the hand's orientation held",
    "robot": {
        "example_robot_data": "panda",  # the [robots] extra
        "locked_joints": {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02},
    },
    "tasks": [
        {"type": "frame_position", "frame": "panda_hand", "axes": ["x", "y", "z"]},
        {"type": "frame_orientation", "frame": "panda_hand", "K": 5.0, "weight": 30.0},
    ],
    "ik": {"method": "drift_qp", "K": 10.0},
    "objective": [{"type": "kinetic", "metric": "mass"}, {"type": "potential", "wp": 0.05}],
    "trajectory": {"type": "circle", "radius": 0.1, "plane": ["y", "z"], "dt": 0.002,
                   "duration": 3.0},
}


def main() -> None:
    args = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    args.add_argument("--out", default="results/panda_pose", help="results folder")
    out = args.parse_args().out
    config = parse_config(EXPERIMENT, "examples/panda_pose.py")
    summary = run_experiment(config, out_dir=out)[1]
    m = summary["metrics"]
    print(f"{summary['name']}: {m['steps']} steps on joints {', '.join(summary['joint_names'])}")
    print(f"position error max {m['tracking_error_max']:.3g} m, orientation error max "
          f"{m['orientation_error_max']:.3g} rad; positive work "
          f"{m['energy']['positive_work']:.3g} J")
    print(f"written to {out}/ (open replay.html, or: prrr-pin replay {out})")


if __name__ == "__main__":
    main()
