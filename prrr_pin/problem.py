"""The problem every method solves at one step, and what it returns::

    min  1/2 qd^T W qd + c^T qd                              objective terms
    s.t. J qd = v                      (hard methods)        tasks
         or + 1/2 sum_rows w_r (J_r qd - v_r)^2 in the objective (soft methods)
         lower <= qd <= upper                                 limits
         l <= C qd <= u                                       general inequalities (n_in rows)

The parts fill one preallocated problem in place each step; a method returns a
:class:`StepResult` (the same object every call: copy what you keep).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .native import core

#: What happened in one step, recorded for every step: SOLVED, DAMPED, SCALED, FAILED, LIMITED
#: (an IntEnum, defined once in the core: cpp/src/constants.hpp)
Status = core.Status


class StepProblem:
    """The arrays of one step's problem for ``nv`` joints, ``m`` task rows and ``n_in``
    general inequalities, allocated once."""

    def __init__(self, nv: int, m: int, n_in: int = 0):
        self.W = np.zeros((nv, nv))  #: (nv, nv) quadratic objective, symmetric
        self.c = np.zeros(nv)  #: (nv,) linear objective
        self.J = np.zeros((m, nv))  #: (m, nv) the stacked tasks' Jacobians
        self.v = np.zeros(m)  #: (m,) the stacked tasks' commanded rates
        self.lower = np.full(nv, -np.inf)  #: (nv,) velocity box [m/s or rad/s]
        self.upper = np.full(nv, np.inf)
        self.C = np.zeros((n_in, nv))  #: (n_in, nv) general inequalities l <= C qd <= u
        self.l = np.zeros(n_in)
        self.u = np.zeros(n_in)
        self.weights = np.ones(m)  #: (m,) the soft methods' weight of each task row
        #: the one weight every row shares, None when they differ (set by :meth:`set_weights`)
        self.weight: float | None = 1.0

    @property
    def nv(self) -> int:
        return self.W.shape[0]

    @property
    def m(self) -> int:
        return self.J.shape[0]

    @property
    def n_in(self) -> int:
        return self.C.shape[0]

    def set_weights(self, weights: np.ndarray) -> None:
        """The task rows' weights (m,), each > 0."""
        self.weights[:] = weights
        if not np.all(self.weights > 0.0):
            raise InputError(f"task weights must be positive, got {self.weights}")
        same = self.weights.min() == self.weights.max() if self.m else True
        self.weight = float(self.weights[0]) if same and self.m else None

    def check(self, name: str, nv: int, m: int, n_in: int = 0) -> None:
        """The arrays' sizes against those the method ``name`` was built for: a wrong size
        would end in a BLAS message or, broadcast, in a wrong answer. Raises ValueError."""
        arrays = {"W": self.W, "c": self.c, "J": self.J, "v": self.v, "lower": self.lower,
                  "upper": self.upper, "C": self.C, "l": self.l, "u": self.u}
        try:
            got = {key: a.shape for key, a in arrays.items()}
        except AttributeError:
            raise InputError(f"{name}: W, c, J, v, lower, upper, C, l and u must be numpy "
                             "arrays") from None
        want = {"W": (nv, nv), "c": (nv,), "J": (m, nv), "v": (m,), "lower": (nv,),
                "upper": (nv,), "C": (n_in, nv), "l": (n_in,), "u": (n_in,)}
        if got != want:
            given = ", ".join(f"{key} {shape}" for key, shape in got.items())
            raise InputError(
                f"{name} was built for {nv} joints, {m} task rows and {n_in} inequality rows: "
                f"W ({nv}, {nv}), J ({m}, {nv}), C ({n_in}, {nv}), c, lower and upper ({nv},), "
                f"v ({m},), l and u ({n_in},); given {given}")


@dataclass(slots=True)
class StepResult:
    """A method's answer for one step."""

    qdot: np.ndarray = field(default_factory=lambda: np.zeros(0))  #: (nv,) always finite
    status: Status = Status.SOLVED
    alpha: float = 1.0  #: the share of v applied (below 1 on a SCALED step)
    iterations: int = 0  #: the QP solver's iterations (0: no QP solved)
    solver_time: float = 0.0  #: wall time in the numerical solver (LAPACK, proxsuite) [s]
