"""The kinetic term wk/2 qd^T D(q) qd (paper eq. 1), or ``wk/2 |qd|^2`` with the identity metric
(the paper's case 1: the pseudo-inverse)."""

from __future__ import annotations

from typing import Literal

import numpy as np

from ..context import BuildContext
from ..errors import InputError
from ..native import core
from ..schema import PositiveFloat, Section
from . import ObjectiveTerm

Metric = Literal["identity", "mass"]


class Kinetic(core.Kinetic):
    """W part wk D(q) (``metric="mass"``) or wk I (``metric="identity"``), computed by the
    core (cpp/src/objective.cpp); ``quadratic(state)`` gives it as (wk, A)."""

    def __init__(self, wk: float = 1.0, metric: Metric = "mass"):
        if not wk > 0.0:
            raise InputError(f"wk must be positive (it weights the metric), got {wk}")
        if metric not in ("identity", "mass"):
            raise InputError(f"metric must be 'identity' or 'mass', got {metric!r}")
        super().__init__(wk, metric == "mass")
        self.metric = metric

    def value(
        self, q: np.ndarray, qdot: np.ndarray, kinetic: np.ndarray, gravity: np.ndarray
    ) -> np.ndarray:
        mass = self.metric == "mass"
        quadratic = 2.0 * kinetic if mass else np.einsum("ki,ki->k", qdot, qdot)
        return 0.5 * self.wk * quadratic


class KineticOptions(Section):
    metric: Metric = "mass"
    """The kinetic term's metric: "mass", D(q) (the paper's case 2), or "identity" (case 1,
    the pseudo-inverse)."""
    wk: PositiveFloat = 1.0
    """Weight wk of the kinetic term wk/2 qd^T D qd."""

    def objective_term(self, context: BuildContext) -> ObjectiveTerm | None:
        return Kinetic(self.wk, self.metric)
