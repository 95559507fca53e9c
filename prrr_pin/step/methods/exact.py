"""The exact routes the methods take where proxsuite stops short (rare: a stiff problem, a face
proxsuite's tolerance cannot settle), on scipy's solvers; the compiled methods call them
(cpp/src/bind_kinds.cpp), each returning None where it finds no solution, so a step reports
FAILED only where none exists."""

from __future__ import annotations

import math

import numpy as np

from ...deferred import deferred
from ...native import core

linalg = deferred("scipy.linalg")
optimize = deferred("scipy.optimize")
#: general inequality rows l <= C qd <= u, as (C, l, u)
Rows = tuple[np.ndarray, np.ndarray, np.ndarray]


def finite(*arrays: np.ndarray) -> bool:
    """Whether every entry is finite: a sum of squares is NaN or inf if any entry is (faster
    than np.isfinite(...).all() on these sizes)."""
    total = 0.0
    for a in arrays:
        flat = a.ravel("K")
        total += flat.dot(flat)
    return math.isfinite(total)


def box_least_squares(
    W: np.ndarray, c: np.ndarray, J: np.ndarray, v: np.ndarray, weights: np.ndarray,
    lower: np.ndarray, upper: np.ndarray,
) -> np.ndarray | None:
    """The drift QP solved exactly as bounded least squares (scipy's BVLS, an active-set
    method): 1/2 qd^T (W + J^T diag(w) J) qd + (c - J^T diag(w) v)^T qd = ``1/2 |A qd - b|^2 +
    const`` with A = [L^T; sqrt(w) J], b = [-L^-1 c; sqrt(w) v], W = L L^T, which squares no
    stiff matrix; ``weights`` w (m,) per row. Joints whose box is a point are held there. None
    where W is not positive definite or the terms are not finite."""
    if not finite(W, c, J, v, weights):
        return None
    try:
        L = linalg.cholesky(W, lower=True)
    except (np.linalg.LinAlgError, ValueError):
        return None
    root = np.sqrt(weights)
    A = np.vstack([L.T, root[:, None] * J])
    b = np.concatenate([-linalg.solve_triangular(L, c, lower=True), root * v])
    qdot = lower.copy()
    free = upper > lower
    if not free.any():
        return qdot
    b -= A[:, ~free] @ lower[~free]
    result = optimize.lsq_linear(A[:, free], b, bounds=(lower[free], upper[free]), method="bvls")
    if result.status < 1 or not np.all(np.isfinite(result.x)):
        return None
    qdot[free] = np.clip(result.x, lower[free], upper[free])
    return qdot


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
    x = result.x
    if not np.all(np.isfinite(x)):
        return None
    # exit mode 8, "positive directional derivative for linesearch": no descent left at the
    # precision of ftol, where it stops on an optimum more often than not (a step of the
    # collision limit, 2e-7 from proxsuite's answer); a point that meets every constraint to
    # the margin a bound counts as active within is taken, any other is not
    if not (result.success or (result.status == 8 and _meets(x, lower, upper, equality, rows))):
        return None
    return np.clip(x, lower, upper)


def _meets(x: np.ndarray, lower: np.ndarray, upper: np.ndarray,
           equality: tuple[np.ndarray, np.ndarray] | None, rows: Rows | None,
           tol: float = core.MARGIN) -> bool:
    """Whether x meets the box, A x = b and the rows, each to ``tol`` [m/s or rad/s]."""
    inside = bool(np.all(x >= lower - tol) and np.all(x <= upper + tol))
    if equality is not None:
        A, b = equality
        inside = inside and bool(np.all(np.abs(A @ x - b) <= tol))
    if rows is not None:
        G, h = one_sided(rows)
        inside = inside and bool(np.all(G @ x <= h + tol))
    return inside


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


def largest_scale(
    J: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray,
    rows: Rows | None = None,
) -> tuple[np.ndarray, float] | None:
    """max alpha  s.t.  J qd = alpha v,  lower <= qd <= upper,  l <= C qd <= u (``rows``),
    0 <= alpha <= 1, as a linear program (HiGHS): (qd, alpha) at the optimum, None when the
    problem has no solution."""
    n, m = J.shape[1], J.shape[0]
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    bounds = np.column_stack([np.append(lower, 0.0), np.append(upper, 1.0)])
    A_ub = b_ub = None
    if rows is not None:
        G, b_ub = one_sided(rows)
        A_ub = np.column_stack([G, np.zeros(G.shape[0])])  # the rows do not scale with alpha
    result = optimize.linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=np.column_stack([J, -v]),
                     b_eq=np.zeros(m), bounds=bounds, method="highs")
    if result.status != 0 or not np.all(np.isfinite(result.x)):
        return None
    return np.clip(result.x[:-1], lower, upper), float(result.x[-1])


def closest_in_box(
    J: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> np.ndarray | None:
    """``argmin |J qd - v|^2`` in the box by scipy's bounded least squares (BVLS, exact): stage 1's
    route where proxsuite stops short. None where it does not converge."""
    result = optimize.lsq_linear(J, v, bounds=(lower, upper), method="bvls")
    return result.x if result.status >= 1 else None
