"""prrr_pin: energy-optimal inverse kinematics of redundant arms on Pinocchio and proxsuite.

Data flows one way: config -> robot, tasks, objective terms, limits, method -> step loop ->
energy account -> results, plots, replay (README.md, docs/architecture.md). The names below are
imported on first use, so that ``import prrr_pin`` (and the ``prrr-pin`` command's start)
stays light.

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
    "Robot": "robot", "KinematicState": "state",
    "Task": "tasks", "FramePosition": "tasks.frame_position",
    "FrameOrientation": "tasks.frame_orientation",
    "Objective": "objective", "ObjectiveTerm": "objective", "Kinetic": "objective.kinetic",
    "Potential": "objective.potential", "Posture": "objective.posture",
    "Limit": "limits", "Inequality": "limits", "Limits": "limits",
    "VelocityLimit": "limits.velocity", "PositionLimit": "limits.position",
    "AccelerationLimit": "limits.acceleration", "TorqueLimit": "limits.torque",
    "StepProblem": "problem", "StepResult": "problem", "Status": "problem",
    "Method": "methods", "Analytic": "methods.analytic", "BoundedQP": "methods.bounded_qp",
    "DriftQP": "methods.drift_qp", "Prioritized": "methods.prioritized",
    "Circle": "trajectories.circle", "Line": "trajectories.line",
    "Orientation": "trajectories.orientation", "paper_circle": "trajectories.circle",
    "simulate": "loop", "pipeline": "loop", "Recording": "recording",
    "account": "energy", "EnergyRecord": "recording", "energy_metrics": "energy",
    "ExperimentConfig": "config", "load_config": "config", "parse_config": "config",
    "Experiment": "experiment", "build": "experiment", "register": "registry",
    "read_run": "results", "ResultsError": "results",
    "run_experiment": "outputs", "write_results": "outputs",
    "PrrrPinError": "errors", "ConfigError": "errors", "ModelError": "errors",
    "MissingExtraError": "extras", "prrr_urdf": "shipped",
    "load_sweep": "sweep", "run_sweep": "sweep",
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
