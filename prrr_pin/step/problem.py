"""The problem every method solves at one step, and what it returns::

    min  1/2 qd^T W qd + c^T qd                              objective terms
    s.t. J qd = v                      (hard methods)        tasks
         or + 1/2 sum_rows w_r (J_r qd - v_r)^2 in the objective (soft methods)
         lower <= qd <= upper                                 limits
         l <= C qd <= u                                       general inequalities (n_in rows)

The parts fill one preallocated problem in place each step; a method returns a
:class:`StepResult` (the same object every call: copy what you keep). All three are the
compiled core's (cpp/src/core.hpp, bound in cpp/src/bind_kinds.cpp): a problem's arrays
are read in place and set whole, to their shapes.
"""

from __future__ import annotations

from ..native import core

#: What happened in one step, recorded for every step: SOLVED, DAMPED, SCALED, FAILED, LIMITED
#: (an IntEnum, defined once in the core: cpp/src/constants.hpp)
Status = core.Status
#: ``StepProblem(nv, m, n_in=0)``: W (nv, nv), c (nv,), J (m, nv), v (m,), lower and upper
#: (nv,), C (n_in, nv), l and u (n_in,), and the task rows' weights (``set_weights``)
StepProblem = core.StepProblem
#: ``StepResult()``: qdot (nv,), status, alpha, iterations, solver_time [s]
StepResult = core.StepResult
