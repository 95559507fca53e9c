"""The kinetic term wk/2 qd^T D(q) qd (paper eq. 1), or ``wk/2 |qd|^2`` with the identity metric
(the paper's case 1: the pseudo-inverse)."""

from __future__ import annotations

from typing import Literal

import numpy as np

from ...errors import ConfigError, InputError
from ...native import core
from ...schema import PositiveFloat
from ..context import BuildContext
from . import TermOptions

Metric = Literal["identity", "mass"]


class Kinetic(core.Kinetic):
    """W part wk D(q) (``metric="mass"``) or wk I (``metric="identity"``), computed by the
    core (cpp/src/objective/kinetic.cpp); ``quadratic(state)`` gives it as (wk, A)."""

    def __init__(self, wk: float = 1.0, metric: Metric = "mass"):
        if not wk > 0.0:
            raise InputError(f"wk must be positive (it weights the metric), got {wk}")
        if metric not in ("identity", "mass"):
            raise InputError(f"metric must be 'identity' or 'mass', got {metric!r}")
        super().__init__(wk, metric == "mass")
        self.metric = metric


class KineticOptions(TermOptions):
    type: Literal["kinetic"]
    """The kinetic term ``wk/2 qd^T D(q) qd`` (or ``wk/2 |qd|^2``)."""
    metric: Metric = "mass"
    """"mass", D(q) (the paper's case 2), or "identity" (case 1, the pseudo-inverse)."""
    wk: PositiveFloat = 1.0
    """Weight wk of the term."""

    def build(self, context: BuildContext, key: str) -> Kinetic:
        """Raises ConfigError where the mass metric is singular at q0 (links without inertia):
        the objective then has no minimum."""
        if self.metric == "mass":
            eig = np.linalg.eigvalsh(context.start.D)
            if not eig[0] > 1e-10 * max(eig[-1], 1.0):
                links = ", ".join(context.robot.massless_links()) or "none without mass"
                raise ConfigError(f"{key}.metric: mass, but D(q0) is singular (smallest "
                                  f"eigenvalue {eig[0]:.3g}; links without inertia: {links}): "
                                  "give them an <inertial> or use metric: identity")
        return Kinetic(self.wk, self.metric)
