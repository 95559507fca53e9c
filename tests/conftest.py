"""Shared fixtures: the PRRR model and oracles that share no code with prrr_pin."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import yourdfpy
from hypothesis import settings

from prrr_pin.model import RobotModel

ROOT = Path(__file__).resolve().parents[1]
PRRR_URDF = ROOT / "urdf" / "prrr.urdf"
LINKS = (1.0, 0.8, 0.6)  # l1, l2, l3 [m], README parameter table
Q_START = np.array([0.0, 0.5, -1.0, 0.8])


@pytest.fixture(scope="session")
def prrr() -> RobotModel:
    return RobotModel.from_urdf(PRRR_URDF, "ee", ["x", "z"])


@pytest.fixture(scope="session")
def prrr_yourdf() -> yourdfpy.URDF:
    return yourdfpy.URDF.load(str(PRRR_URDF), load_meshes=False, build_collision_scene_graph=False)


def paper_fk(q: np.ndarray) -> np.ndarray:
    """ERRATA eq. 14: end-effector (x, y) of the PRRR; y is the URDF's z."""
    l1, l2, l3 = LINKS
    a1, a12, a123 = np.cumsum(q[1:])
    return np.array([
        q[0] + l1 * np.cos(a1) + l2 * np.cos(a12) + l3 * np.cos(a123),
        l1 * np.sin(a1) + l2 * np.sin(a12) + l3 * np.sin(a123),
    ])


def paper_jacobian(q: np.ndarray) -> np.ndarray:
    """ERRATA eq. 15 with the indices corrected."""
    l1, l2, l3 = LINKS
    a1, a12, a123 = np.cumsum(q[1:])
    s1, s12, s123 = np.sin([a1, a12, a123])
    c1, c12, c123 = np.cos([a1, a12, a123])
    return np.array([
        [1.0, -l1 * s1 - l2 * s12 - l3 * s123, -l2 * s12 - l3 * s123, -l3 * s123],
        [0.0, l1 * c1 + l2 * c12 + l3 * c123, l2 * c12 + l3 * c123, l3 * c123],
    ])


def random_prrr_q(rng: np.random.Generator) -> np.ndarray:
    return np.r_[rng.uniform(-2.0, 2.0), rng.uniform(-2.5, 2.5, 3)]


# CI runs the property tests on hypothesis's fixed example sequence, so a red CI reproduces;
# locally every run draws new examples.
settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    settings.load_profile("ci")
