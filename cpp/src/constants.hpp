// The constants, statuses and solver settings of a step, defined here once: the compiled parts
// use them, and prrr_pin's Python reads them from prrr_pin._core (bindings.cpp binds each).
#pragma once

namespace prrr {

// what happened in one step; recorded for every step (prrr_pin.Status)
enum Status : int {
  SOLVED = 0,  // the method's problem solved as posed
  DAMPED = 1,  // analytic, near a singular configuration: damped, J qd = v only approximately
  SCALED = 2,  // qp, J qd = v infeasible in the box: solved for the largest feasible alpha v
  FAILED = 3,  // no solution; qdot is zero for this step
  LIMITED = 4  // prioritized, J qd = v infeasible in the box: the closest task velocity it allows
};

// samples of the references set at a time: their temporaries stay below a megabyte however long
// the run (sampled whole, 10^6 steps took 11 MB beyond the recorded arrays)
constexpr int kChunk = 8192;
// the least time between two of a run's reports [s]: a report takes the GIL, and runs in
// threads side by side would otherwise wait on each other a hundred times a run; Ctrl-C still
// stops a run within a millisecond or a hundredth of it
constexpr double kReportSpacing = 1e-3;
// a step's phases, timed: the kinematic state and the task rows; assembly (objective, box and
// the method's own arithmetic); the numerical solver (the result's solver_time); integration;
// recording the arrays
constexpr int kPhases = 5;
constexpr const char* kPhaseNames[kPhases] = {"terms", "assembly", "solver", "integrate",
                                              "record"};

// [m/s or rad/s] a bound closer than this to a QP's answer counts as active
constexpr double kMargin = 1e-6;
// relative to the size of its terms: a gradient entry or a multiplier this close to zero counts
// as zero, a residual of an equality this small as met, on a face of the box
constexpr double kFaceTol = 1e-9;
// [m/s or rad/s] a residual |J qd - v| below this counts as the task met (prioritized)
constexpr double kResidualTol = 1e-9;

// proxsuite's dense QP, to absolute tolerance 1e-9 on the residuals and on the duality gap
// (without the gap test proxsuite stopped 1.6e-6 short of an active bound, its objective 2e-4
// above cvxopt's), at most 100 iterations (the shipped configs need 25 at most; an infeasible
// problem proxsuite did not detect ran 16 s to its default 10000): X(setting, value) for each
#define PRRR_QP_SETTINGS(X)                                                        \
  X(max_iter, 100) X(eps_abs, 1e-9) X(eps_rel, 0.0) X(check_duality_gap, true) \
  X(eps_duality_gap_abs, 1e-9) X(eps_duality_gap_rel, 0.0) X(verbose, false)

}  // namespace prrr
