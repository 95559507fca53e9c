"""The paper's drift-corrected form (eq. 33-38, ERRATA): the tasks as weighted least-squares
terms, so the box never makes the problem infeasible."""

from __future__ import annotations

from typing import Literal

from ...native import core
from . import MethodOptions


class DriftQP(core.DriftQP):
    """The tasks as least-squares terms, each row r weighted by w_r (its task's weight):

        min 1/2 qd^T (W + J^T diag(w) J) qd + (c - J^T diag(w) v)^T qd   s.t.  box

    i.e. the objective plus sum_r w_r/2 (J_r qd - v_r)^2. The weight [wt] sets how hard tracking
    is pushed against the objective terms: too small and gravity wins (the arm sags off the
    path), too large and the problem is stiff near singular configurations (the joint
    velocities chatter) and costs solver iterations (README: the measured trade-off on the
    paper's circle). Each step starts from the bounds active in the last answer and moves face
    by face to the optimum's, one Cholesky solve a face; proxsuite solves the step only where
    that does not settle, and where it stops short the exact route decides
    (:mod:`prrr_pin.step.methods.exact`). ``DriftQP(nv, m, n_in=0)``.
    """


class DriftQPOptions(MethodOptions):
    method: Literal["drift_qp"]

    def build(self, nv: int, m: int, n_in: int) -> DriftQP:
        return DriftQP(nv, m, n_in)
