"""prrr_pin: energy-optimal inverse kinematics of redundant arms on Pinocchio and proxsuite.

Data flows one way: config -> robot, tasks, objective terms, limits, method -> step loop ->
energy account -> results, plots, replay (README.md, docs/architecture.md). Three groups: here
the robot and the configuration (the schema, the registry of parts, the experiment that builds
them), in ``step/`` the step, its parts and its loop, in ``app/`` the commands, files, figures,
replay and sweeps. The names below are imported on first use, so that ``import prrr_pin`` (and
the ``prrr-pin`` command's start) stays light.

    from prrr_pin import run_experiment
    rec, summary = run_experiment("prrr:drift_corrected", out_dir="results/mine")
"""

from __future__ import annotations

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

# an editable install also lists the checkout's root, the parent of the folders it maps into
# the package (configs/, urdf/): the package's path holds the package alone
__path__[:] = [p for p in __path__ if Path(p).resolve() != Path(__file__).resolve().parents[1]]

try:
    __version__ = version("prrr_pin")
except PackageNotFoundError:  # run from a checkout that was not installed
    __version__ = "0+unknown"

#: public name -> the module that defines it
_WHERE = {
    "Robot": "robot", "KinematicState": "step.state",
    "Task": "step.tasks", "FramePosition": "step.tasks.frame_position",
    "FrameOrientation": "step.tasks.frame_orientation",
    "CenterOfMass": "step.tasks.center_of_mass",
    "Objective": "step.objective", "ObjectiveTerm": "step.objective",
    "Kinetic": "step.objective.kinetic", "Potential": "step.objective.potential",
    "Posture": "step.objective.posture", "Losses": "step.objective.losses",
    "RecordedSteps": "step.objective",
    "Limit": "step.limits", "Inequality": "step.limits", "Limits": "step.limits",
    "VelocityLimit": "step.limits.velocity", "PositionLimit": "step.limits.position",
    "AccelerationLimit": "step.limits.acceleration", "TorqueLimit": "step.limits.torque",
    "CollisionLimit": "step.limits.collision", "ContactLimit": "step.limits.contact",
    "StepProblem": "step.problem", "StepResult": "step.problem", "Status": "step.problem",
    "Method": "step.methods", "Analytic": "step.methods.analytic",
    "BoundedQP": "step.methods.bounded_qp", "DriftQP": "step.methods.drift_qp",
    "Prioritized": "step.methods.prioritized", "Preview": "step.methods.preview",
    "Circle": "step.trajectories.circle", "Line": "step.trajectories.line",
    "Sine": "step.trajectories.sine",
    "Orientation": "step.trajectories.orientation", "paper_circle": "step.trajectories.circle",
    "simulate": "step.loop", "pipeline": "step.loop", "Recording": "step.recording",
    "account": "step.energy", "EnergyRecord": "step.recording", "energy_metrics": "step.energy",
    "ContactRecord": "step.recording",
    "ExperimentConfig": "config", "load_config": "config", "parse_config": "config",
    "Experiment": "experiment", "build": "experiment", "simulate_many": "experiment",
    "register": "registry",
    "read_run": "app.results", "ResultsError": "app.results",
    "run_experiment": "app.outputs", "write_results": "app.outputs",
    "run_optimum": "app.outputs", "solve_optimum": "optimum", "OptimumOptions": "optimum",
    "Optimum": "optimum",
    "PrrrPinError": "errors", "ConfigError": "errors", "ModelError": "errors",
    "MissingExtraError": "extras", "prrr_urdf": "app.shipped",
    "load_sweep": "app.sweep", "run_sweep": "app.sweep",
}
__all__ = ["__version__", *_WHERE]


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module 'prrr_pin' has no attribute {name!r}")
    value = getattr(import_module(f".{_WHERE[name]}", __name__), name)
    globals()[name] = value  # imported once
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
