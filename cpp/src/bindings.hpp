// The Python face of the core (prrr_pin._core), one file per kind of part: each binds its
// classes under their Python names.
#pragma once

#include <nanobind/nanobind.h>

#include "core.hpp"

namespace prrr {

namespace nb = nanobind;

void bind_state(nb::module_& m);      // bind_state.cpp: the kinematic state
void bind_objective(nb::module_& m);  // bind_objective.cpp: the objective terms
void bind_limits(nb::module_& m);     // bind_limits.cpp: the limits
void bind_tasks(nb::module_& m);      // bind_tasks.cpp: the tasks
void bind_methods(nb::module_& m);    // bind_methods.cpp: the step problem, the methods

}  // namespace prrr
