// The objective terms' Python face: each built-in term bound under its Python name, with the
// parts it defines callable from Python (the tests and your own code call them).
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>

#include "bindings.hpp"

namespace prrr {

namespace {

// a term's part (quadratic: s, A; linear: r, b) at the state, as a new array
template <class T, class Array, bool (T::*part)(State&, double&, const Array*&)>
nb::tuple part_of(T& term, State& state) {
  double scale;
  const Array* array;
  (term.*part)(state, scale, array);
  return nb::make_tuple(scale, Array(*array));
}

constexpr const char* kQuadratic = "its part of W as (s, A (nv, nv)), new arrays";
constexpr const char* kLinear = "its part of c as (r, b (nv,)), new arrays";

}  // namespace

void bind_objective(nb::module_& m) {
  nb::class_<Term>(m, "Term", "an objective term the core computes");
  nb::class_<Kinetic, Term>(m, "Kinetic",
                            "the kinetic term wk/2 qd^T D(q) qd (paper eq. 1): W part wk D(q), "
                            "or wk I with the identity metric (the paper's case 1)")
      .def(nb::init<double, bool>(), nb::arg("wk"), nb::arg("mass_metric"))
      .def_ro("wk", &Kinetic::wk)
      .def_ro("mass_metric", &Kinetic::mass_metric, "D(q) as the metric, else I")
      .def("quadratic", &part_of<Kinetic, MatrixXd, &Kinetic::quadratic>, nb::arg("state"),
           kQuadratic);
  nb::class_<Potential, Term>(m, "Potential",
                              "the gravity potential's rate wp g(q)^T qd = wp dU/dt (paper eq. "
                              "1): c part wp g(q)")
      .def(nb::init<double>(), nb::arg("wp"))
      .def_ro("wp", &Potential::wp)
      .def("linear", &part_of<Potential, VectorXd, &Potential::linear>, nb::arg("state"),
           kLinear);
  nb::class_<Posture, Term>(m, "Posture",
                            "weight/2 |qd - gain (q_ref (-) q)|^2: W part weight I, c part "
                            "-weight gain (q_ref (-) q)")
      .def(nb::init<VectorXd, double, double>(), nb::arg("q_ref"), nb::arg("weight"),
           nb::arg("gain"))
      .def_ro("q_ref", &Posture::q_ref, "(nq,) the posture kept near")
      .def_ro("weight", &Posture::weight)
      .def_ro("gain", &Posture::gain, "[1/s]")
      .def("quadratic", &part_of<Posture, MatrixXd, &Posture::quadratic>, nb::arg("state"),
           kQuadratic)
      .def("linear", &part_of<Posture, VectorXd, &Posture::linear>, nb::arg("state"), kLinear);
}

}  // namespace prrr
