"""The kinematic state of one step: one Pinocchio pass at q, which every task, objective term
and limit of the step reads (the core's class, cpp/src/state.cpp; the compiled
loop hands its own to parts written in Python)::

    KinematicState(robot).update(q)   joint placements and Jacobians (forward kinematics
                                      included), D(q) by CRBA (symmetric positive definite),
                                      g(q) = dU/dq
    state.frame(frame_id)             (pose, (6, nv) Jacobian), placed once per update
    state.nonlinear_effects(v)        h(q, v) = C(q, v) v + g(q)

The arrays it returns are new ones: they never alias the core's.
"""

from __future__ import annotations

from ..native import core

KinematicState = core.KinematicState
