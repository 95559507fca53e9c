"""The gravity potential's rate wp g(q)^T qd = wp dU/dt (paper eq. 1)."""

from __future__ import annotations

from typing import Literal

from ...native import core
from ...schema import NonNegativeFloat
from ..context import BuildContext
from . import TermOptions


class Potential(core.Potential):
    """c part wp g(q), computed by the core (cpp/src/objective/potential.cpp);
    ``linear(state)`` gives it as (wp, g)."""

    def __init__(self, wp: float = 0.0):
        super().__init__(wp)


class PotentialOptions(TermOptions):
    type: Literal["potential"]
    """The potential term wp g(q)^T qd, the rate of change of gravity's potential energy."""
    wp: NonNegativeFloat
    """Weight wp of the term."""

    def build(self, context: BuildContext, key: str) -> Potential:
        return Potential(self.wp)
