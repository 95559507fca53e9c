"""Tracking first, energy second: a lexicographic pair of QPs, with no weight to tune."""

from __future__ import annotations

from typing import Literal

from ...native import core
from . import MethodOptions


class Prioritized(core.Prioritized):
    """Lexicographic: the task as closely as the box allows, then the least energy::

        stage 1:  w = J qd1,  qd1 in argmin |J qd - v|^2  s.t.  lower <= qd <= upper
        stage 2:  min 1/2 qd^T W qd + c^T qd  s.t.  J qd = w,  lower <= qd <= upper

    w is unique (the least-squares objective is strictly convex in J qd), and so is the answer
    (W > 0). Where J qd = v has a solution in the box, w = v and the answer is
    :class:`~prrr_pin.step.methods.bounded_qp.BoundedQP`'s, and the step reports ``SOLVED``; where
    not, ``LIMITED``: the smallest tracking residual the box allows. Each stage's answer is made
    exact on the face of the box it lies on (cpp/src/methods/prioritized.cpp says why).
    ``Prioritized(nv, m, n_in=0)``.
    """


class PrioritizedOptions(MethodOptions):
    method: Literal["prioritized"]

    def build(self, nv: int, m: int, n_in: int) -> Prioritized:
        return Prioritized(nv, m, n_in)
