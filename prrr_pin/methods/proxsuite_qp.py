"""What the QP methods share: proxsuite's dense solver, built once and updated each step, and
the shortcut that skips it where no bound is active."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
from proxsuite import proxqp

from ..native import core
from ..problem import StepProblem
from . import linalg, optimize

_clock = time.perf_counter
#: general inequality rows l <= C qd <= u, as (C, l, u)
Rows = tuple[np.ndarray, np.ndarray, np.ndarray]
#: [m/s or rad/s] a bound closer than this to a QP's answer counts as active
MARGIN: float = core.MARGIN
#: relative to the size of its terms: a gradient entry or a multiplier this close to zero
#: counts as zero, a residual of an equality this small as met, on a face of the box
FACE_TOL: float = core.FACE_TOL
_SOLVED = proxqp.QPSolverOutput.PROXQP_SOLVED
_WARM = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
_COLD = proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS


def dense_qp(n: int, n_eq: int, n_in: int = 0) -> proxqp.dense.QP:
    """A dense box-constrained proxsuite QP (``n_eq`` equality rows, ``n_in`` general
    inequality rows), with the core's settings (cpp/src/constants.hpp: tolerance 1e-9 on the
    residuals and the duality gap, at most 100 iterations)."""
    qp = proxqp.dense.QP(n, n_eq, n_in, True)
    for setting, value in core.QP_SETTINGS.items():
        setattr(qp.settings, setting, value)
    return qp


def finite(*arrays: np.ndarray) -> bool:
    """Whether every entry is finite: a sum of squares is NaN or inf if any entry is (faster
    than np.isfinite(...).all() on these sizes)."""
    total = 0.0
    for a in arrays:
        flat = a.ravel("K")
        total += flat.dot(flat)
    return math.isfinite(total)


def within(
    x: np.ndarray | float, lower: np.ndarray, upper: np.ndarray, margin: float = 0.0
) -> bool:
    """Whether x lies in the box, at least ``margin`` from either side (NaN never does)."""
    return bool((x - lower).min() >= margin and (upper - x).min() >= margin)


class ProxsuiteQP:
    """Builds a proxsuite problem once (``init`` on the first step), then ``update`` + ``solve``.

    A solve warm-starts from the previous result when that one was solved, and starts from
    proxsuite's equality-constrained guess otherwise: measured here, warm-starting from no
    result or from an infeasible one made proxsuite report feasible problems infeasible or run
    to its iteration limit. proxsuite's dense solver reads only the lower triangle of H: every
    H given here is full and symmetric.

    Where no bound is active the box changes nothing. After a step whose answer touched no
    bound (by more than ``MARGIN``), the next step first computes the optimum without the box
    (a Cholesky solve) and calls proxsuite only when that leaves the box; after a step with an
    active bound it goes straight to proxsuite, warm. The answer is the same either way (the
    guess decides only which solve comes first). A proxsuite solve after skipped steps starts
    from proxsuite's own guess, not from its stale last result. ``skips_when_slack=False``
    keeps a QP out of this (the scaling QP, which only runs when the box binds).

    ``guesses_active_set`` (a QP in the box alone): after every solved step, the next step
    starts from the bounds active in this one's answer and moves face by face to the
    optimum's (:func:`box_qp_on_face`), the optimum without the box being the guess with none
    active; proxsuite runs only when that does not settle.
    """

    def __init__(self, qp: proxqp.dense.QP, skips_when_slack: bool = True,
                 guesses_active_set: bool = False):
        self.qp = qp
        self._skips_when_slack = skips_when_slack
        self._guesses = guesses_active_set
        #: the bounds the next step's guess holds active: lower, upper (nv,) each
        self.at_lower = np.zeros(qp.model.dim, dtype=bool)
        self.at_upper = np.zeros(qp.model.dim, dtype=bool)
        self._ready = False
        self._warm = False
        self.iterations = 0  #: solver iterations of the last solve
        self.solver_time = 0.0
        self.x = np.zeros(qp.model.dim)  #: the last solution (proxsuite's array: copy to keep)
        #: whether the next step first tries the optimum without the box
        self.try_unbounded = True
        #: whether the last step's optimum without the box lay inside it (proxsuite skipped)
        self.inside_box = False

    def qp_solve(self, H, g, A, b, lower, upper, rows: Rows | None = None) -> bool:
        """One update and solve (its time added to ``solver_time``); True when solved. A
        problem with a NaN or an infinity in H, g, A or b is not solved: proxsuite would run
        to its iteration limit on it. ``rows``: the general inequalities (C, l, u), for a
        problem built with them."""
        qp = self.qp
        self.inside_box = False
        if not finite(H, g) or (A is not None and not finite(A, b)) or (
                rows is not None and not finite(rows[0])):
            self.try_unbounded = False
            return False
        C, low, high = (None, None, None) if rows is None else rows
        start = _clock()
        if self._ready:
            qp.update(H=H, g=g, A=A, b=b, C=C, l=low, u=high, l_box=lower, u_box=upper)
        else:
            qp.init(H, g, A, b, C, low, high, lower, upper)
            self._ready = True
        qp.solve()
        self.solver_time += _clock() - start
        results = qp.results  # each access of qp.results converts it: read it once
        info, self.x = results.info, results.x
        self.iterations += info.iter
        solved = info.status == _SOLVED and math.isfinite(self.x.dot(self.x))
        self._start_next(warm=solved)
        if self._guesses and rows is None:  # the bounds this answer lies on, for the next
            mark_held(self.x, lower, upper, self.at_lower, self.at_upper)
            self.try_unbounded = solved
            return solved
        self.at_lower[:] = self.at_upper[:] = False
        self.try_unbounded = (
            solved and self._skips_when_slack and within(self.x, lower, upper, MARGIN)
            and (rows is None or within(rows[0] @ self.x, rows[1], rows[2], MARGIN))
        )
        return solved

    def _start_next(self, warm: bool) -> None:
        """The next solve warm-starts from this result, or starts from proxsuite's guess."""
        if warm != self._warm:
            self._warm = warm
            self.qp.settings.initial_guess = _WARM if warm else _COLD

    def bypassed(
        self, found: bool, qdot: np.ndarray, lower: np.ndarray, upper: np.ndarray,
        rows: Rows | None = None,
    ) -> bool:
        """True, and proxsuite is skipped this step, when the optimum without the box was
        ``found`` and qdot lies in the box and meets the ``rows`` (NaN never does)."""
        self.inside_box = found and within(qdot, lower, upper) and (
            rows is None or within(rows[0] @ qdot, rows[1], rows[2]))
        if self.inside_box:
            self._start_next(warm=False)
        return self.inside_box


def mark_held(
    x: np.ndarray, lower: np.ndarray, upper: np.ndarray, at_lower: np.ndarray,
    at_upper: np.ndarray,
) -> None:
    """Marks in ``at_lower`` and ``at_upper`` (nv,) the bounds x lies on, to ``MARGIN``: a
    point box of a joint counts as its lower bound."""
    np.less_equal(x, lower + MARGIN, out=at_lower)
    np.greater_equal(x, upper - MARGIN, out=at_upper)
    at_upper &= ~at_lower


def box_qp_on_face(
    H: np.ndarray, g: np.ndarray, lower: np.ndarray, upper: np.ndarray, at_lower: np.ndarray,
    at_upper: np.ndarray,
) -> np.ndarray | None:
    """min 1/2 x^T H x + g^T x in the box (H > 0), from a guess of its active bounds
    (:func:`settled`, ``at_lower`` and ``at_upper`` updated in place to the answer's): on a
    face, the held x at their bounds and the others from H_ff x_f = -(g_f + H_fh x_h), one
    Cholesky solve of H with the held rows and columns those of the identity; the multipliers
    of the held bounds the gradient H x + g, signs checked exactly. The optimum, or None where
    the guess does not settle (then a solver decides). With none held, x = -H^-1 g."""
    n = g.size

    def on_face(x: np.ndarray, free: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        held = ~free
        if held.any():
            A = H.copy()
            A[held] = 0.0
            A[:, held] = 0.0
            A[held, held] = 1.0
            x[free] = 0.0
            b = g + H @ x
            b[held] = -x[held]
        else:
            A, b = H, g
        _, x, info = linalg.lapack.dposv(A, b)
        if info != 0:
            return None
        np.negative(x, out=x)
        return x, H @ x + g

    if not (at_lower.any() or at_upper.any()):  # the common step: the box changes nothing
        _, x, info = linalg.lapack.dposv(H, g)
        np.negative(x, out=x)
        if info == 0 and within(x, lower, upper):
            return x
    return settled(np.zeros(n), lower, upper, at_lower, at_upper, np.zeros(n, bool), on_face,
                   0.0)


def settled(
    qdot: np.ndarray, lower: np.ndarray, upper: np.ndarray, at_lower: np.ndarray,
    at_upper: np.ndarray, kept: np.ndarray,
    on_face: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray] | None],
    size: float,
) -> np.ndarray | None:
    """A box QP's answer found exactly by guessing its face: the bounds ``at_lower`` and
    ``at_upper`` held (updated in place to the answer's face), ``on_face(qdot, free)`` the
    answer with the held joints at their bounds and the multipliers of every bound (>= 0 on a
    lower bound held, <= 0 on an upper), or None where the face has none. Then a free joint out
    of the box is held at the bound it crossed (the worst first), else a held bound whose
    multiplier has the wrong sign by more than ``size`` is freed (the worst first), and where
    the face has no answer the held joint that started farthest from its bound (``qdot``) is
    freed; never a ``kept`` one, nor a joint whose box is a point. The face is solved again, up
    to 2 nv + 1 times; the answer, or None where it does not settle."""
    held_off = kept | (upper <= lower)  # never freed
    gap = np.minimum(qdot - lower, upper - qdot)  # how far each joint started from its bounds
    for _ in range(2 * qdot.size + 1):
        held = at_lower | at_upper
        solved = on_face(np.where(at_lower, lower, np.where(at_upper, upper, qdot)), ~held)
        if solved is None:
            loose = np.where(held & ~held_off, gap, -np.inf)
            k = int(loose.argmax())
            if loose[k] == -np.inf:
                return None
            at_lower[k] = at_upper[k] = False
            continue
        qdot, multiplier = solved
        outside = np.maximum(lower - qdot, qdot - upper)
        outside[held] = 0.0
        k = int(outside.argmax())
        if outside[k] > 0.0:
            (at_lower if qdot[k] < lower[k] else at_upper)[k] = True
            continue
        wrong = np.where(at_lower, -multiplier, np.where(at_upper, multiplier, 0.0))
        wrong[held_off] = 0.0
        k = int(wrong.argmax())
        if wrong[k] <= size:
            return qdot
        at_lower[k] = at_upper[k] = False
    return None


def rows_of(problem: StepProblem) -> Rows | None:
    """The problem's general inequalities, None where it has none."""
    return (problem.C, problem.l, problem.u) if problem.n_in else None


def active_set_qp(
    H: np.ndarray, g: np.ndarray, lower: np.ndarray, upper: np.ndarray, start: np.ndarray,
    equality: tuple[np.ndarray, np.ndarray] | None = None, rows: Rows | None = None,
) -> np.ndarray | None:
    """min 1/2 x^T H x + g^T x in the box, with A x = b (``equality``) and the ``rows``, by
    scipy's SLSQP (an active-set SQP, exact on a convex QP) from ``start``: the route where
    proxsuite stops short. None where it does not converge."""
    if rows is not None:  # SLSQP from outside the rows can stall: start from an LP's point
        start = feasible_point(lower, upper, equality, rows)
        if start is None:
            return None
    constraints = []
    if equality is not None:
        A, b = equality
        constraints.append({"type": "eq", "fun": lambda x: A @ x - b, "jac": lambda x: A})
    if rows is not None:
        G, h = one_sided(rows)
        constraints.append({"type": "ineq", "fun": lambda x: h - G @ x, "jac": lambda x: -G})
    result = optimize.minimize(
        lambda x: 0.5 * x @ H @ x + g @ x, np.clip(start, lower, upper),
        jac=lambda x: H @ x + g, method="SLSQP", bounds=list(zip(lower, upper, strict=True)),
        constraints=constraints, options={"ftol": 1e-14, "maxiter": 300},
    )
    if not result.success or not np.all(np.isfinite(result.x)):
        return None
    return np.clip(result.x, lower, upper)


def feasible_point(
    lower: np.ndarray, upper: np.ndarray, equality: tuple[np.ndarray, np.ndarray] | None,
    rows: Rows,
) -> np.ndarray | None:
    """A qd in the box with A qd = b (``equality``) and l <= C qd <= u, by a linear program
    (HiGHS); None where there is none."""
    G, h = one_sided(rows)
    A_eq, b_eq = (None, None) if equality is None else equality
    result = optimize.linprog(np.zeros(lower.size), A_ub=G, b_ub=h, A_eq=A_eq, b_eq=b_eq,
                     bounds=np.column_stack([lower, upper]), method="highs")
    return result.x if result.status == 0 else None


def one_sided(rows: Rows) -> tuple[np.ndarray, np.ndarray]:
    """l <= C x <= u as G x <= h, the sides that are finite only: G = [-C; C], h = [-l; u]."""
    C, low, high = rows
    below, above = np.isfinite(low), np.isfinite(high)
    return np.vstack([-C[below], C[above]]), np.concatenate([-low[below], high[above]])


def least_energy_on_face(
    W: np.ndarray, c: np.ndarray, J: np.ndarray, w: np.ndarray, lower: np.ndarray,
    upper: np.ndarray, qdot: np.ndarray, forced_lower: np.ndarray, forced_upper: np.ndarray,
) -> np.ndarray | None:
    """min 1/2 qd^T W qd + c^T qd s.t. J qd = w in the box, solved exactly on a face
    (:func:`settled`, from the bounds ``qdot`` lies on to ``MARGIN``, the ``forced`` ones held
    throughout): the free joints F from J_F qd_F = w - J_h qd_h, whose rank may be below J's
    (prioritized's stage 2, where w is short of v: J_F^T (w - v) = 0), as qd_F = J_F^+ r + N z,
    N a basis of J_F's null space and z the least energy along it (one Cholesky solve of
    N^T W_FF N); the multipliers of the held bounds W qd + c + J^T lam, lam the least-norm
    multipliers of J qd = w. None where J qd = w has no solution on a face tried, the energy
    along it has no unique least, or it does not settle."""
    size = FACE_TOL * (1.0 + np.abs(W).max() * np.abs(qdot).max() + np.abs(c).max())
    met = FACE_TOL * (1.0 + np.abs(J).max() * np.abs(qdot).max() + np.abs(w).max())
    cut = negligible(J)

    def on_face(qdot: np.ndarray, free: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        if free.any():
            U, s, V, N = range_and_null(J[:, free], cut)
            qdot[free] = V @ ((U.T @ (w - J[:, ~free] @ qdot[~free])) / s)
            if N.shape[1]:
                try:
                    z = linalg.solve(N.T @ W[np.ix_(free, free)] @ N,
                                     -N.T @ (W @ qdot + c)[free], assume_a="pos")
                except np.linalg.LinAlgError:  # not positive definite along J_F's null space
                    return None
                qdot[free] += N @ z
        if np.abs(J @ qdot - w).max() > met:
            return None
        gradient = W @ qdot + c
        if free.any():
            gradient += J.T @ (-U @ ((V.T @ gradient[free]) / s))
        return qdot, gradient

    at_lower, at_upper = np.empty(qdot.size, bool), np.empty(qdot.size, bool)
    mark_held(qdot, lower, upper, at_lower, at_upper)
    at_lower |= forced_lower
    at_upper |= forced_upper
    at_upper &= ~at_lower
    return settled(qdot, lower, upper, at_lower, at_upper, forced_lower | forced_upper, on_face,
                   size)


def negligible(J: np.ndarray) -> float:
    """A singular value of some of J's columns below this counts as zero: max(J.shape) eps
    times J's largest entry in size, numpy's rank test on the scale of the whole J (a joint
    that does not move the task, its column 1e-16 from roundoff, has no rank on its own)."""
    return max(J.shape) * np.finfo(float).eps * float(np.abs(J).max())


def range_and_null(
    A: np.ndarray, cut: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A's singular value decomposition cut to its rank r, the singular values above ``cut``:
    (U_r, s_r, V_r, N) with A = U_r diag(s_r) V_r^T, so A^+ = V_r diag(1/s_r) U_r^T, and N an
    orthonormal basis of A's null space."""
    U, s, Vt = np.linalg.svd(A)
    rank = int((s > cut).sum())
    return U[:, :rank], s[:rank], Vt[:rank].T, Vt[rank:].T
