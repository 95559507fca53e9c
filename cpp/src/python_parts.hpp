// A part written in Python, run inside the compiled step: a task, objective term, box limit,
// inequality limit or method of prrr_pin's Python protocols (prrr_pin.step.tasks.Task, ...), called
// through these adapters with the step's State, bound as prrr_pin.KinematicState (q, D, g,
// frame(id), nonlinear_effects(v)), or its Problem (prrr_pin.StepProblem). Only its own call
// costs Python time, and it holds the GIL only for that call (the loop runs without it).
#pragma once

#include <nanobind/nanobind.h>

#include "core.hpp"

namespace prrr {

namespace nb = nanobind;

// compute(state, reference, i) -> (e, J_e, ff); its reference set by set_python_reference
std::unique_ptr<Task> python_task(nb::object task, int n_rows, VectorXd gain, double weight);
// quadratic(state) -> (s, A) and linear(state) -> (r, b), each where the term defines it
std::unique_ptr<Term> python_term(nb::object term, bool quadratic, bool linear, int nv);
// bounds(q, qdot_previous, dt) -> (lo, hi)
std::unique_ptr<BoxLimit> python_limit(nb::object limit);
// rows(state, qdot_previous, dt) -> (C, l, u)
std::unique_ptr<RowLimit> python_inequality(nb::object limit, int n_rows);

// solve(problem) -> a StepResult or an object with its fields (qdot, status, alpha,
// iterations, solver_time), for nv joints, m task rows and n_in inequality rows
std::unique_ptr<Method> python_method(nb::object method, int nv, int m, int n_in);

// the reference a Python task reads (its reference(t)); false where ``task`` is a built-in one
bool set_python_reference(Task& task, nb::object reference);

}  // namespace prrr
