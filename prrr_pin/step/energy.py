"""What a recorded run cost: kinetic and potential energy, the method's objective, joint
torques, power and work, from the recorded motion alone (no re-simulation).

Per step k = 0..N-1 (qd_k acts on [t_k, t_k+1]; the arm is at rest before t_0, ``qd_-1 = 0``)::

    T_k   = 1/2 qd_k^T D(q_k) qd_k                    kinetic energy [J]
    obj_k = wk/2 qd_k^T W qd_k + wp g(q_k)^T qd_k     the objective each step minimised (eq. 1)
    v_k   = (qd_k-1 + qd_k) / 2,   a_k = (qd_k - qd_k-1) / dt
    tau_k = D(q_k) a_k + C(q_k, v_k) v_k + g(q_k)     joint torques, by RNEA [N m or N]
    P_k   = tau_k^T v_k                               mechanical power [W]

and per sample U(q_k) [J]. On the recorded motion the work sum_k P_k dt equals T at the end
plus the change of U, to within the discretisation (the tests check it on every shipped
config).

On a free-flyer base held by contacts, the base's rows of tau_k are no actuator's: the held
frames' forces f_k supply them (the least-norm f with J_c,base^T f = tau_base), and tau_k is
the joints' torques with those forces taken off, tau_k - J_c^T f_k (its base rows then zero).
Held frames do no work (J_c qd = 0), so the work account above still holds.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..native import core
from ..robot import Robot
from .limits.contact import ContactLimit, held_drift
from .loop import CHUNK, chunks, in_core
from .objective import Objective, RecordedSteps
from .recording import ContactRecord, EnergyRecord, Recording, StepEnergy


def motion_dynamics(robot: Robot, contacts: ContactLimit | None = None) -> Any:
    """The core's dynamics along recorded steps on a copy of ``robot``'s model (its loops over
    the steps in the core: 1.5 us a step against 4.0 us for the same Pinocchio calls from
    Python on the PRRR), with the frames ``contacts`` hold (their forces split off tau)."""
    frames = [] if contacts is None else list(contacts.frame_ids)
    return core.Dynamics(robot.core_model, frames, contacts is not None and contacts.orientation)


def account(robot: Robot, rec: Recording, objective: Objective, dt: float,
            contacts: ContactLimit | None = None) -> EnergyRecord:
    """The energy account of ``rec``, run on ``robot`` with ``objective`` and steps of ``dt``
    seconds; with ``contacts`` (a free-flyer base's), what they supply into ``rec.contacts``.
    T, U, g and the core's terms' values are the step loop's where the recording holds them
    (``rec.at_steps``, taken: it is cleared), computed along the steps otherwise; a term
    written in Python adds its own ``value`` at the recorded steps. The steps go CHUNK at a
    time (a Python term's temporaries stay small however long the run), ``qd_-1 = 0``."""
    n, nv = rec.n_steps, robot.nv
    dynamics = motion_dynamics(robot, contacts)
    known = rec.at_steps
    from_loop = known is not None and known.kinetic.size == n
    # the loop recorded the values of the terms its pipeline copied (loop.in_core); a term of
    # your own gives its value at recorded steps; a built-in's subclass whose parts Python
    # computes has the built-in's value, in the core
    own = [term for term in objective.terms if in_core(term) is None and hasattr(term, "value")]
    computed = [term for term in objective.terms if not hasattr(term, "value")
                and (not from_loop or in_core(term) is None)]
    if not from_loop:
        # g a view of one row more: where n = 0, strides the core takes (numpy gives an
        # empty array zero strides)
        known = StepEnergy(np.empty(n), np.empty(n + 1), np.empty((n + 1, nv))[:n],
                           np.zeros(n))
        dynamics.states_along(rec.q, rec.qdot, known.kinetic, known.potential, known.gravity)
    out = EnergyRecord(  # the loop's T, U and objective are the account's as they are
        kinetic_energy=known.kinetic, objective=known.objective, torque=np.empty((n, nv)),
        power=np.empty(n), potential_energy=known.potential,
    )
    forces = np.empty((n, 0 if contacts is None else contacts.n_rows))
    held = None
    if contacts is not None:
        drift, turn = held_drift(contacts, robot, rec.q)
        held = ContactRecord(forces, drift, turn, np.array(contacts.names, dtype=str))
    values = np.empty(min(n, CHUNK))
    previous = np.zeros(nv)
    for steps in chunks(n, CHUNK):
        q, qdot = rec.q[steps], rec.qdot[steps]
        dynamics.account(q, qdot, previous, dt, out.torque[steps], out.power[steps],
                         forces[steps])
        if computed:
            core.objective_along(robot.core_model, computed, q, qdot, previous, dt,
                                 values[: len(qdot)])
            out.objective[steps] += values[: len(qdot)]
        if own:
            before = np.concatenate([previous[None], qdot[:-1]])
            recorded = RecordedSteps(q, qdot, before, dt, known.kinetic[steps],
                                     known.gravity[steps])
            for term in own:
                out.objective[steps] += term.value(recorded)
        previous = qdot[-1]
    rec.contacts = held
    rec.at_steps = None  # taken: its g goes
    return out


def energy_metrics(
    rec: Recording, dt: float, joint_names: Sequence[str], effort_limit: np.ndarray,
    actuated: slice | None = None,
) -> dict[str, Any]:
    """A run's energy figures, from its account ``rec.energy``:

    kinetic_integral [J s] sum T dt; kinetic_peak, kinetic_final [J] (T of the last step);
    potential_change [J] U at the end minus U at the start; work [J] sum P dt; positive_work
    [J] sum over the ``actuated`` joints (default: all) and the steps of max(tau_i v_i, 0) dt,
    what actuators that cannot recover energy draw; joule_losses [s] sum over the joints with
    an effort limit and the steps of (tau_i / effort_i)^2 dt, the copper losses of motors
    sized to their efforts (None if no joint has one); torque_peak per joint [N m or N];
    effort_ratio_peak, the largest ``|tau_i|`` / effort limit over the joints with one (None
    if none has); start_velocity_jump, the largest ``|qd_0|`` component, the jump from rest
    commanded at t = 0."""
    record = rec.energy
    assert record is not None, "the run has no energy account"
    first, last, _ = (slice(None) if actuated is None else actuated).indices(rec.qdot.shape[1])
    # each array read once, in the core (cpp/src/figures.cpp)
    figures = core.energy_figures(record.kinetic_energy, record.potential_energy, record.power,
                                  record.torque, rec.qdot, dt, effort_limit, first, last)
    return {
        "kinetic_integral": figures.kinetic_integral,
        "kinetic_peak": figures.kinetic_peak,
        "kinetic_final": figures.kinetic_final,
        "potential_change": figures.potential_change,
        "work": figures.work,
        "positive_work": figures.positive_work,
        "joule_losses": figures.joule_losses,
        "torque_peak": dict(zip(joint_names, figures.torque_peak.tolist(), strict=True)),
        "effort_ratio_peak": figures.effort_ratio_peak,
        "start_velocity_jump": figures.start_velocity_jump,
    }
