"""The paper's three ways to choose the joint velocity of one step.

All share one signature, ``solve(terms, v, lower, upper) -> (qdot, status)``: the model terms at
q, the commanded task velocity v (m,) [m/s], the velocity box (nv,) each. Notation of ERRATA.md:
W = wk D(q) (``metric="mass"``) or wk I (``metric="identity"``), c = wp g(q).

- :class:`Analytic`: the closed form of the equality-constrained problem (eq. 8-10, ERRATA sign);
  it ignores the box.
- :class:`BoundedQP`: the same problem with the box, on proxsuite (eq. 28-32, ERRATA).
- :class:`DriftQP`: the task as a weighted least-squares term, so the box can never make it
  infeasible (eq. 33-38, ERRATA); paired with v = xd_d + K e it corrects drift.

A returned joint velocity is always finite. A step whose problem could not be solved returns
zero velocity with status ``FAILED``: an unsolved iterate never reaches the integrator.
Each method keeps ``solver_time``, the wall time [s] its last solve spent in the numerical
solver (LAPACK, or proxsuite's update and solve); the rest of ``solve`` is assembly.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from enum import IntEnum
from typing import Literal, Protocol

import numpy as np
from proxsuite import proxqp
from scipy.linalg import blas, cholesky, lapack, solve_triangular
from scipy.optimize import linprog, lsq_linear

from .model import ModelTerms

Metric = Literal["identity", "mass"]

# LAPACK directly: numpy.linalg costs about 12 us a call on 4x4 systems, these about 2 us
_clock = time.perf_counter
_cholesky_solve = lapack.dposv  # (a, b) -> (cholesky factor, a^-1 b, info)
_symmetric_eigenvalues = lapack.dsyev  # (a, compute_v=0) -> (ascending eigenvalues, _, info)
_gemm = blas.dgemm  # (alpha, a, b, beta, c, trans_a) -> alpha op(a) b + beta c, in one call
_gemv = blas.dgemv  # (alpha, a, x, beta, y, trans) -> alpha op(a) x + beta y


class Status(IntEnum):
    """What happened in one step; recorded for every step."""

    SOLVED = 0  #: the method's problem solved as posed
    DAMPED = 1  #: analytic, near a singular configuration: damped, J qd = v only approximately
    SCALED = 2  #: qp, J qd = v infeasible in the box: solved for the largest feasible alpha v
    FAILED = 3  #: no solution; qdot is zero for this step


class Method(Protocol):
    name: str
    solver_time: float

    def solve(
        self, terms: ModelTerms, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, Status]: ...


@dataclass(frozen=True)
class Energy:
    """Weights of the cost wk/2 qd^T D qd + wp g^T qd (eq. 1); ``metric`` picks D(q) or I."""

    wk: float = 1.0
    wp: float = 0.0
    metric: Metric = "mass"

    def __post_init__(self) -> None:
        if not self.wk > 0.0:
            raise ValueError(f"wk must be positive (it weights the metric), got {self.wk}")
        if self.metric not in ("identity", "mass"):
            raise ValueError(f"metric must be 'identity' or 'mass', got {self.metric!r}")

    def fill(self, terms: ModelTerms, W: np.ndarray, c: np.ndarray) -> None:
        """W = wk D (or wk I) and c = wp g, written in place."""
        if self.metric == "mass":
            np.multiply(terms.D, self.wk, out=W)
        else:
            W[:] = 0.0
            W.flat[:: W.shape[0] + 1] = self.wk
        np.multiply(terms.g, self.wp, out=c)

    def value(self, kinetic: np.ndarray, qdot: np.ndarray, gravity: np.ndarray) -> np.ndarray:
        """The cost wk/2 qd^T W qd + wp g^T qd (eq. 1) of recorded steps, one per row of
        ``qdot`` and ``gravity`` (g(q)), given their kinetic energies 1/2 qd^T D qd [J]."""
        mass = self.metric == "mass"
        quadratic = 2.0 * kinetic if mass else np.einsum("ki,ki->k", qdot, qdot)
        return 0.5 * self.wk * quadratic + self.wp * np.einsum("ki,ki->k", gravity, qdot)


def check_step(
    name: str, nv: int, m: int, terms: ModelTerms, v: np.ndarray, lower: np.ndarray,
    upper: np.ndarray,
) -> None:
    """A step's arrays against the sizes the method was built for: a wrong size would end in a
    BLAS message or, broadcast, in a wrong answer. Raises ValueError naming the sizes."""
    try:
        got = (terms.J.shape, terms.D.shape, terms.g.shape, v.shape, lower.shape, upper.shape)
    except AttributeError:
        raise ValueError(f"{name}: J, D, g, v, lower and upper must be numpy arrays") from None
    if got != ((m, nv), (nv, nv), (nv,), (m,), (nv,), (nv,)):
        names = ("J", "D", "g", "v", "lower", "upper")
        given = ", ".join(f"{n} {shape}" for n, shape in zip(names, got, strict=True))
        raise ValueError(
            f"{name} was built for {nv} joints and {m} task rows: J ({m}, {nv}), D ({nv}, {nv}),"
            f" g, lower and upper ({nv},), v ({m},); given {given}"
        )


class Analytic:
    """Closed form of min 1/2 qd^T W qd + c^T qd s.t. J qd = v (eq. 8-10 with ERRATA):

        B = (J W^-1 J^T)^-1,   G = W^-1 J^T B,   qd = G v - (I - G J) W^-1 c

    computed as qd = W^-1 J^T B (v + J W^-1 c) - W^-1 c with two Cholesky solves. Near a
    singular configuration J W^-1 J^T loses rank; its eigenvalues are then floored at
    ``singular_tol`` times the largest (B = (J W^-1 J^T + mu I)^-1 with mu >= 0 the smallest
    shift that does it: damped least squares) and the step reports ``DAMPED``.
    The velocity box is not used.
    """

    name = "analytic"

    def __init__(self, nv: int, m: int, energy: Energy, singular_tol: float = 1e-4):
        self.nv, self.m = nv, m  #: the joints and task rows it was built for
        self.energy = energy
        self.singular_tol = singular_tol
        self._W = np.zeros((nv, nv))
        self._c = np.zeros(nv)
        self._rhs = np.zeros((nv, m + 1))
        self._diag = np.arange(m)
        self.solver_time = 0.0

    def solve(
        self, terms: ModelTerms, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, Status]:
        J, m = terms.J, self.m
        check_step(self.name, self.nv, m, terms, v, lower, upper)
        self.energy.fill(terms, self._W, self._c)
        self._rhs[:, :m] = J.T
        self._rhs[:, m] = self._c
        start = _clock()
        _, X, info = _cholesky_solve(self._W, self._rhs)  # [W^-1 J^T | W^-1 c]
        self.solver_time = _clock() - start
        if info != 0:  # W not positive definite: a URDF without proper inertias
            return np.zeros_like(self._c), Status.FAILED
        Winv_Jt, Winv_c = X[:, :m], X[:, m]
        A = J @ Winv_Jt
        start = _clock()
        eig, _, _ = _symmetric_eigenvalues(A, compute_v=0)
        self.solver_time += _clock() - start
        floor = max(self.singular_tol * eig[-1], 1e-12)
        status = Status.SOLVED
        if eig[0] < floor:
            A[self._diag, self._diag] += floor - eig[0]
            status = Status.DAMPED
        b = v + J @ Winv_c
        start = _clock()
        _, y, info = _cholesky_solve(A, b)
        self.solver_time += _clock() - start
        qdot = Winv_Jt @ y - Winv_c
        if info != 0 or not math.isfinite(qdot.dot(qdot)):  # NaN terms pass LAPACK's checks
            return np.zeros_like(self._c), Status.FAILED
        return qdot, status


def dense_qp(n: int, n_eq: int) -> proxqp.dense.QP:
    """A dense box-constrained proxsuite QP, to absolute tolerance 1e-9 on the residuals and
    on the duality gap. Without the gap test proxsuite stopped 1.6e-6 short of an active
    bound with an objective 2e-4 above cvxopt's (measured here on a random 4-DoF box QP).

    At most 100 iterations: the shipped configs need 25 at most, while an infeasible problem
    that proxsuite did not detect ran 16 s to its default limit (10000); such a step now
    fails in about a millisecond."""
    qp = proxqp.dense.QP(n, n_eq, 0, True)
    qp.settings.max_iter = 100
    qp.settings.eps_abs = 1e-9
    qp.settings.eps_rel = 0.0
    qp.settings.check_duality_gap = True
    qp.settings.eps_duality_gap_abs = 1e-9
    qp.settings.eps_duality_gap_rel = 0.0
    qp.settings.verbose = False
    return qp


_MARGIN = 1e-6  # [m/s or rad/s] a bound closer than this to a QP's answer counts as active
_SOLVED = proxqp.QPSolverOutput.PROXQP_SOLVED
_WARM = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
_COLD = proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS


def _finite(*arrays: np.ndarray) -> bool:
    """Whether every entry is finite: a sum of squares is NaN or inf if any entry is (faster
    than np.isfinite(...).all() on these sizes)."""
    total = 0.0
    for a in arrays:
        flat = a.ravel("K")
        total += flat.dot(flat)
    return math.isfinite(total)


def _within(
    x: np.ndarray | float, lower: np.ndarray, upper: np.ndarray, margin: float = 0.0
) -> bool:
    """Whether x lies in the box, at least ``margin`` from either side (NaN never does)."""
    return bool((x - lower).min() >= margin and (upper - x).min() >= margin)


class _QPBase:
    """Builds a proxsuite problem once (``init`` on the first step), then ``update`` + ``solve``.

    A solve warm-starts from the previous result when that one was solved, and starts from
    proxsuite's equality-constrained guess otherwise: measured here, warm-starting from no
    result or from an infeasible one made proxsuite report feasible problems infeasible or run
    to its iteration limit. proxsuite's dense solver reads only the lower triangle of H: every
    H given here is full and symmetric.

    Where no bound is active the box changes nothing. After a step whose answer touched no
    bound (by more than ``_MARGIN``), the next step first computes the optimum without the box
    (a Cholesky solve) and calls proxsuite only when that leaves the box; after a step with an
    active bound it goes straight to proxsuite, warm. The answer is the same either way (the
    guess decides only which solve comes first). A proxsuite solve after skipped steps starts
    from proxsuite's own guess, not from its stale last result. ``skips_when_slack=False``
    keeps a QP out of this (the scaling QP, which only runs when the box binds).
    """

    def __init__(self, qp: proxqp.dense.QP, skips_when_slack: bool = True):
        self.qp = qp
        self._skips_when_slack = skips_when_slack
        self._ready = False
        self._warm = False
        self.iterations = 0  #: solver iterations of the last solve
        self.solver_time = 0.0
        self.x = np.zeros(qp.model.dim)  #: the last solution (proxsuite's array: copy to keep)
        #: whether the last step's optimum without the box lay inside it (proxsuite not called)
        self.inside_box = False
        self._try_unbounded = True

    def _solve(self, H, g, A, b, lower, upper) -> bool:
        """One update and solve (its time added to ``solver_time``); True when solved. A
        problem with a NaN or an infinity in H, g, A or b is not solved: proxsuite would run
        to its iteration limit on it."""
        qp = self.qp
        self.inside_box = False
        if not _finite(H, g) or (A is not None and not _finite(A, b)):
            self._try_unbounded = False
            return False
        start = _clock()
        if self._ready:
            qp.update(H=H, g=g, A=A, b=b, l_box=lower, u_box=upper)
        else:
            qp.init(H, g, A, b, None, None, None, lower, upper)
            self._ready = True
        qp.solve()
        self.solver_time += _clock() - start
        results = qp.results  # each access of qp.results converts it: read it once
        info, self.x = results.info, results.x
        self.iterations = info.iter
        solved = info.status == _SOLVED and math.isfinite(self.x.dot(self.x))
        self._start_next(warm=solved)
        self._try_unbounded = (
            solved and self._skips_when_slack and _within(self.x, lower, upper, _MARGIN)
        )
        return solved

    def _start_next(self, warm: bool) -> None:
        """The next solve warm-starts from this result, or starts from proxsuite's guess."""
        if warm != self._warm:
            self._warm = warm
            self.qp.settings.initial_guess = _WARM if warm else _COLD

    def _bypassed(
        self, found: bool, qdot: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> bool:
        """True, and proxsuite is skipped this step, when the optimum without the box was
        ``found`` and qdot lies in the box (NaN never does)."""
        self.inside_box = found and _within(qdot, lower, upper)
        if self.inside_box:
            self.iterations = 0
            self._start_next(warm=False)
        return self.inside_box


class BoundedQP(_QPBase):
    """min 1/2 qd^T W qd + c^T qd  s.t.  J qd = v,  lower <= qd <= upper  (eq. 28-32, ERRATA).

    When no joint velocity inside the box gives J qd = v (the solver reports it), the command
    is scaled along its own direction: the step takes the largest alpha in [0, 1] for which
    J qd = alpha v has a solution in the box, and among those solutions the one of least
    energy (:class:`_LargestScale`). The task direction is kept and the arm slows down; the
    step reports ``SCALED`` and :attr:`alpha` holds alpha. Where proxsuite stops short on that
    problem, a linear program settles it exactly (:meth:`_exact_scaling`), so a step reports
    ``FAILED`` only when no alpha has a solution in the box. The optimum without the box is
    :class:`Analytic`'s (undamped); inside the box it is the answer.
    """

    name = "qp"

    def __init__(self, nv: int, m: int, energy: Energy):
        super().__init__(dense_qp(nv, m))
        self.nv, self.m = nv, m  #: the joints and task rows it was built for
        self.energy = energy
        self.alpha = 1.0  #: scale applied to v in the last step
        self._W = np.zeros((nv, nv))
        self._c = np.zeros(nv)
        self._scaling = _LargestScale(nv, m)
        #: whether the scaling QP stopped short since the last step solved as posed: the
        #: scaled steps in between go to the exact route directly
        self._scaling_stalls = False
        self._unbounded = Analytic(nv, m, energy)

    def solve(
        self, terms: ModelTerms, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, Status]:
        check_step(self.name, self.nv, self.m, terms, v, lower, upper)
        self.alpha = 1.0
        self.solver_time = 0.0
        if self._try_unbounded:
            qdot, status = self._unbounded.solve(terms, v, lower, upper)
            self.solver_time = self._unbounded.solver_time
            if self._bypassed(status == Status.SOLVED, qdot, lower, upper):
                return qdot, Status.SOLVED
        W, c, J = self._W, self._c, terms.J
        self.energy.fill(terms, W, c)
        if self._solve(W, c, J, v, lower, upper):
            self._scaling_stalls = False
            return self.x.copy(), Status.SOLVED
        scaled = None
        if not self._scaling_stalls:
            scaled = self._scaling.solve(W, c, J, v, lower, upper)
            self.solver_time += self._scaling.solver_time
            self._scaling_stalls = scaled is None
        if scaled is None:
            scaled = self._exact_scaling(W, c, J, v, lower, upper)
        if scaled is None:
            return np.zeros_like(c), Status.FAILED
        qdot, alpha = scaled
        if alpha >= 1.0 - 1e-9:  # proxsuite's infeasibility test fired on a feasible problem:
            return qdot, Status.SOLVED  # at alpha = 1 this is that problem's own optimum
        self.alpha = alpha
        return qdot, Status.SCALED


    def _exact_scaling(
        self, W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray,
        lower: np.ndarray, upper: np.ndarray,
    ) -> tuple[np.ndarray, float] | None:
        """The scaling problem when :class:`_LargestScale`'s solve stops short (its
        near-linear objective can take proxsuite past its iteration cap): the largest alpha by
        a linear program (HiGHS, exact: None only when no alpha in [0, 1] has a solution in
        the box), then the least energy at that alpha by proxsuite, from a cold start; the
        linear program's own joint velocity where that solve fails too."""
        if not _finite(W, c, J, v):
            return None
        start = _clock()
        found = largest_scale(J, v, lower, upper)
        self.solver_time += _clock() - start
        if found is None:
            return None
        qdot, alpha = found
        if self._solve(W, c, J, alpha * v, lower, upper):
            return self.x.copy(), alpha
        return qdot, alpha


def largest_scale(
    J: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, float] | None:
    """max alpha  s.t.  J qd = alpha v,  lower <= qd <= upper,  0 <= alpha <= 1, as a linear
    program (HiGHS): (qd, alpha) at the optimum, None when the problem has no solution."""
    n, m = J.shape[1], J.shape[0]
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    bounds = np.column_stack([np.append(lower, 0.0), np.append(upper, 1.0)])
    result = linprog(cost, A_eq=np.column_stack([J, -v]), b_eq=np.zeros(m), bounds=bounds,
                     method="highs")
    if result.status != 0 or not np.all(np.isfinite(result.x)):
        return None
    return np.clip(result.x[:-1], lower, upper), float(result.x[-1])


class _LargestScale(_QPBase):
    """max alpha - eps (1/2 qd^T W qd + c^T qd)  s.t.  J qd = alpha v,  box,  0 <= alpha <= 1.

    A QP in z = (qd, alpha): alpha as large as the box allows, the energy (weighted by
    ``eps``) choosing among the joint velocities that reach it. The energy term must not be
    too small: at eps = 1e-6 the solver hopped between equally good box corners from one step
    to the next (joint-velocity total variation 1995 on the paper's bounded circle), at 1e-3 it
    did not (21) and tracking changed by 1e-4 m. qd = 0, alpha = 0 is feasible whenever the box
    holds zero, so this problem always has a solution then.
    """

    def __init__(self, nv: int, m: int, eps: float = 1e-3):
        super().__init__(dense_qp(nv + 1, m), skips_when_slack=False)
        self.eps = eps
        self._H = np.zeros((nv + 1, nv + 1))
        self._g = np.zeros(nv + 1)
        self._g[-1] = -1.0
        self._A = np.zeros((m, nv + 1))
        self._b = np.zeros(m)
        self._lower = np.zeros(nv + 1)
        self._upper = np.ones(nv + 1)

    def solve(
        self, W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray,
        lower: np.ndarray, upper: np.ndarray,
    ) -> tuple[np.ndarray, float] | None:
        """(qd, alpha), or None when the solver fails."""
        np.multiply(W, self.eps, out=self._H[:-1, :-1])
        np.multiply(c, self.eps, out=self._g[:-1])
        self._A[:, :-1] = J
        self._A[:, -1] = -v
        self._lower[:-1] = lower
        self._upper[:-1] = upper
        # feasible by construction when the box holds zero: proxsuite's infeasibility test is
        # then switched off, it fired on feasible steps (measured: 42 of 6283 on the paper's
        # circle at its default 1e-4, 2 of 40 in tests/test_methods.py at 1e-12)
        self.qp.settings.eps_primal_inf = 0.0 if _within(0.0, lower, upper) else 1e-12
        self.solver_time = 0.0
        solved = self._solve(self._H, self._g, self._A, self._b, self._lower, self._upper)
        if not solved:
            return None
        z = self.x
        return z[:-1].copy(), float(z[-1])


class DriftQP(_QPBase):
    """The task as a least-squares term (eq. 33-38, ERRATA drift correction):

        min 1/2 qd^T (W + wt J^T J) qd + (c - wt J^T v)^T qd   s.t.  lower <= qd <= upper

    i.e. the energy plus wt/2 |J qd - v|^2. ``wt`` [task weight] sets how hard tracking is
    pushed against the energy terms: too small and gravity wins (the arm sags off the path),
    too large and the problem is stiff near singular configurations (the joint velocities
    chatter) and costs solver iterations. README: measured trade-off on the paper's circle.
    H is positive definite: the optimum without the box is -H^-1 g, the answer when it lies
    inside the box. The problem always has a solution: where proxsuite stops short on it (a
    stiff H, wt of 1e12), :func:`box_least_squares` finds it.
    """

    name = "drift_qp"

    def __init__(self, nv: int, m: int, energy: Energy, task_weight: float = 300.0):
        if not task_weight > 0.0:
            raise ValueError(f"task weight wt must be positive, got {task_weight}")
        super().__init__(dense_qp(nv, 0))
        self.energy = energy
        self.task_weight = task_weight
        self.nv, self.m = nv, m  #: the joints and task rows it was built for
        self._W = np.zeros((nv, nv))
        self._c = np.zeros(nv)

    def solve(
        self, terms: ModelTerms, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, Status]:
        J, wt = terms.J, self.task_weight
        check_step(self.name, self.nv, self.m, terms, v, lower, upper)
        self.energy.fill(terms, self._W, self._c)
        H = _gemm(wt, J, J, 1.0, self._W, trans_a=True)  # W + wt J^T J
        g = _gemv(-wt, J, v, 1.0, self._c, trans=True)  # c - wt J^T v
        self.solver_time = 0.0
        if self._try_unbounded:
            start = _clock()
            _, qdot, info = _cholesky_solve(H, g)  # H^-1 g
            self.solver_time = _clock() - start
            np.negative(qdot, out=qdot)
            if self._bypassed(info == 0, qdot, lower, upper):
                return qdot, Status.SOLVED
        if self._solve(H, g, None, None, lower, upper):
            return self.x.copy(), Status.SOLVED
        start = _clock()  # proxsuite stopped short (a stiff H): the exact route decides
        qdot = box_least_squares(self._W, self._c, J, v, wt, lower, upper)
        self.solver_time += _clock() - start
        if qdot is None:
            return np.zeros_like(g), Status.FAILED
        return qdot, Status.SOLVED


def box_least_squares(
    W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray, wt: float,
    lower: np.ndarray, upper: np.ndarray,
) -> np.ndarray | None:
    """The drift QP solved exactly as bounded least squares (scipy's BVLS, an active-set
    method): 1/2 qd^T (W + wt J^T J) qd + (c - wt J^T v)^T qd = 1/2 |A qd - b|^2 + const with
    A = [L^T; sqrt(wt) J], b = [-L^-1 c; sqrt(wt) v], W = L L^T, which squares no stiff
    matrix. Joints whose box is a point are held there. None where W is not positive
    definite or the terms are not finite."""
    if not _finite(W, c, J, v):
        return None
    try:
        L = cholesky(W, lower=True)
    except (np.linalg.LinAlgError, ValueError):
        return None
    A = np.vstack([L.T, math.sqrt(wt) * J])
    b = np.concatenate([-solve_triangular(L, c, lower=True), math.sqrt(wt) * v])
    qdot = lower.copy()
    free = upper > lower
    if not free.any():
        return qdot
    b -= A[:, ~free] @ lower[~free]
    result = lsq_linear(A[:, free], b, bounds=(lower[free], upper[free]), method="bvls")
    if result.status < 1 or not np.all(np.isfinite(result.x)):
        return None
    qdot[free] = np.clip(result.x, lower[free], upper[free])
    return qdot
