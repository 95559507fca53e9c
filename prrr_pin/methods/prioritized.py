"""Tracking first, energy second: a lexicographic pair of QPs, with no weight to tune."""

from __future__ import annotations

import math
import time

import numpy as np

from ..native import core
from ..problem import Status, StepProblem, StepResult
from . import MethodBase, linalg, optimize
from .bounded_qp import EqualityQP
from .proxsuite_qp import (
    FACE_TOL,
    ProxsuiteQP,
    Rows,
    active_set_qp,
    dense_qp,
    finite,
    least_energy_on_face,
    mark_held,
    negligible,
    range_and_null,
    rows_of,
    settled,
)

_clock = time.perf_counter
#: [m/s or rad/s] a residual ``|J qd - v|`` below this counts as the task met
#: (cpp/src/constants.hpp)
RESIDUAL_TOL: float = core.RESIDUAL_TOL


class Prioritized(MethodBase):
    """Lexicographic: the task as closely as the box allows, then the least energy::

        stage 1:  w = J qd1,  qd1 in argmin |J qd - v|^2  s.t.  lower <= qd <= upper
        stage 2:  min 1/2 qd^T W qd + c^T qd  s.t.  J qd = w,  lower <= qd <= upper

    w is unique (the least-squares objective is strictly convex in J qd), and so is the answer
    (W > 0). Where J qd = v has a solution in the box, w = v and the answer is
    :class:`~prrr_pin.methods.bounded_qp.BoundedQP`'s; the step is tried that way first and
    reports ``SOLVED``. Where not, the step reports ``LIMITED``: the smallest tracking residual
    the box allows. Stage 1 is a proxsuite QP (H = J^T J, positive semi-definite), with
    scipy's bounded least squares (BVLS, exact) where proxsuite stops short; stage 2 is a
    problem known to have a solution (qd1), solved by proxsuite and, where it stops short, by
    scipy's SLSQP from qd1 (:func:`~prrr_pin.methods.proxsuite_qp.active_set_qp`); qd1 itself
    where both stop short. Each stage's answer is then made exact on the face of the box it
    lies on (:func:`closest_on_face`,
    :func:`~prrr_pin.methods.proxsuite_qp.least_energy_on_face`): w lies on the boundary of
    what the box can give, where stage 2's answer moves by up to 1e-6 for a residual of 1e-11
    in J qd = w, so a solver's tolerance would decide it (docs/benchmarks.md). With general
    inequality rows (torque limits) both stages take them, stage 1's exact route is SLSQP
    too, and the solvers' answers stand.
    """

    name = "prioritized"

    def __init__(self, nv: int, m: int, n_in: int = 0):
        super().__init__(nv, m, n_in)
        self._energy = EqualityQP(nv, m, n_in)
        self._closest = ProxsuiteQP(dense_qp(nv, 0, n_in), skips_when_slack=False)
        # stage 2 on a proxsuite problem of its own (after the infeasible first try, the
        # updated one started far off), without the duality-gap test and with up to 1000
        # iterations: its solutions lie on a face of the box, w on the boundary of what the
        # box can give, where the gap test does not settle (docs/benchmarks.md)
        self._energy_closest = EqualityQP(nv, m, n_in)
        self._energy_closest.qp.settings.check_duality_gap = False
        self._energy_closest.qp.settings.max_iter = 1000

    def solve(self, problem: StepProblem) -> StepResult:
        self._check(problem)
        energy, closest, second, out = (self._energy, self._closest, self._energy_closest,
                                        self.result)
        for qp in (energy, closest, second):
            qp.solver_time, qp.iterations = 0.0, 0
        W, c, J, v = problem.W, problem.c, problem.J, problem.v
        lower, upper, rows = problem.lower, problem.upper, rows_of(problem)
        qdot, status = energy.solve(W, c, J, v, lower, upper, rows), Status.SOLVED
        if qdot is None and finite(W, c):  # a NaN objective has no least energy
            found = self._closest_velocity(J, v, lower, upper, rows)
            if found is not None:
                face = None if rows is not None else closest_on_face(J, v, lower, upper, found)
                if face is not None:
                    found = face[0]
                w = J @ found
                met = math.sqrt(float((w - v) @ (w - v))) <= RESIDUAL_TOL
                least = second.solve(W, c, J, w, lower, upper, rows, feasible=True)
                start = _clock()
                if least is None:
                    least = active_set_qp(W, c, lower, upper, found, (J, w), rows)
                if face is not None:
                    exact = least_energy_on_face(W, c, J, w, lower, upper,
                                                 found if least is None else least, *face[1:])
                    least = least if exact is None else exact
                second.solver_time += _clock() - start
                qdot = found if least is None else least
                status = Status.SOLVED if met else Status.LIMITED
        out.solver_time = energy.solver_time + closest.solver_time + second.solver_time
        out.iterations = energy.iterations + closest.iterations + second.iterations
        if qdot is None:
            return self._failed()
        out.qdot, out.status, out.alpha = qdot, status, 1.0
        return out

    def _closest_velocity(
        self, J: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray,
        rows: Rows | None = None,
    ) -> np.ndarray | None:
        """A qd of the limits nearest to J qd = v (stage 1), inside the box; None where the
        terms are not finite or the limits leave no qd."""
        if not finite(J, v) or np.any(lower > upper):
            return None
        H = linalg.blas.dgemm(1.0, J, J, trans_a=True)  # J^T J
        g = linalg.blas.dgemv(-1.0, J, v, trans=True)  # -J^T v
        if self._closest.qp_solve(H, g, None, None, lower, upper, rows):
            return np.clip(self._closest.x, lower, upper)
        start = _clock()
        if rows is None:
            found = closest_in_box(J, v, lower, upper)
        else:
            found = active_set_qp(H, g, lower, upper, self._closest.x, rows=rows)
        self._closest.solver_time += _clock() - start
        if found is None or not np.all(np.isfinite(found)):
            return None
        return np.clip(found, lower, upper)


def closest_in_box(
    J: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> np.ndarray | None:
    """``argmin |J qd - v|^2`` in the box by scipy's bounded least squares (BVLS, exact): stage 1's
    route where proxsuite stops short. None where it does not converge."""
    result = optimize.lsq_linear(J, v, bounds=(lower, upper), method="bvls")
    return result.x if result.status >= 1 else None


def closest_on_face(
    J: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray, qdot: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Stage 1's answer ``qdot`` made exact on its face (the bounds it lies on to ``MARGIN``
    held first, :func:`~prrr_pin.methods.proxsuite_qp.settled`): the free joints F
    moved the least that makes J qd the projection of v onto what they reach, qd_F +=
    J_F^+ (v - J qd); the multipliers of the held bounds are the task gradient G =
    J^T (J qd - v). G is the same at every stage-1 optimum (it depends on w = J qd alone).
    Returns (qd, forced_lower, forced_upper): forced, the held bounds with G nonzero, pushing
    into them (every qd in the box with J qd = w lies on them); None where it does not settle."""
    size = FACE_TOL * (1.0 + np.abs(J).max() * (np.abs(J).max() * np.abs(qdot).max()
                                                + np.abs(v).max()))
    cut = negligible(J)

    def on_face(qdot: np.ndarray, free: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if free.any():
            U, s, V, _ = range_and_null(J[:, free], cut)
            qdot[free] += V @ ((U.T @ (v - J @ qdot)) / s)
        return qdot, J.T @ (J @ qdot - v)

    at_lower, at_upper = np.empty(qdot.size, bool), np.empty(qdot.size, bool)
    mark_held(qdot, lower, upper, at_lower, at_upper)
    qdot = settled(qdot, lower, upper, at_lower, at_upper, np.zeros(qdot.size, bool), on_face,
                   size)
    if qdot is None:
        return None
    gradient = J.T @ (J @ qdot - v)
    return qdot, (qdot <= lower) & (gradient > size), (qdot >= upper) & (gradient < -size)
