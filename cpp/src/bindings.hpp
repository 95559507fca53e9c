// The Python face of the core (prrr_pin._core): bindings.cpp binds the module, bind_state.cpp
// the kinematic state, bind_kinds.cpp the kinds of part; each built-in part binds itself in
// its own file, through a Bound of its own.
#pragma once

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include <vector>

#include "core.hpp"

namespace prrr {

namespace nb = nanobind;

void bind_state(nb::module_& m);  // bind_state.cpp: the robot's model, the kinematic state
void bind_kinds(nb::module_& m);  // bind_kinds.cpp: the kinds' bases, the step problem

// a robot's model as the core holds it (prrr_pin._core.Model, a Robot's core_model): parsed
// once from Pinocchio's archive, shared by the states made of it and copied into each pipeline
// and energy account (a copy costs microseconds where the archive's parse costs hundreds)
struct SharedModel {
  std::shared_ptr<const pinocchio::Model> model;
};

// a part's binding, run by the module after the kinds' bases: a built-in part's file holds one,
//   const Bound python_face([](nb::module_& m) { nb::class_<Kinetic, Term>(m, ...); });
using Binder = void (*)(nb::module_&);
std::vector<Binder>& binders();
struct Bound {
  explicit Bound(Binder bind) { binders().push_back(bind); }
};

// a term's ``part`` (quadratic: s, A; linear: r, b) at the state as (scale, a new array), the
// Python method of each part the term has
template <class T, class Array, bool (T::*part)(State&, double&, const Array*&)>
nb::tuple part_of(T& term, State& state) {
  double scale;
  const Array* array;
  (term.*part)(state, scale, array);
  return nb::make_tuple(scale, Array(*array));
}
constexpr const char* kQuadratic = "its part of W as (s, A (nv, nv)), new arrays";
constexpr const char* kLinear = "its part of c as (r, b (nv,)), new arrays";
// a QP method's
constexpr const char* kInsideBox =
    "whether the last step's optimum without the box lay inside it (proxsuite skipped)";

// the exact routes where proxsuite stops short (Exact), the functions of
// prrr_pin.step.methods.exact (scipy): a QP method's, given to it where it is built
Exact exact_routes();

}  // namespace prrr
