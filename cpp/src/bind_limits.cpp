// The limits' Python face: each built-in limit bound under its Python name, its bounds or rows
// callable from Python (the tests and your own code call them).
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/vector.h>

#include "bindings.hpp"

namespace prrr {

namespace {

// (lo, hi) (nv,) for the step from q after qdot_previous, new arrays
template <class T>
nb::tuple bounds_of(T& limit, const VectorXd& q, const VectorXd& previous, double dt) {
  VectorXd lo(previous.size()), hi(previous.size());
  limit.bounds(q, previous, dt, lo, hi);
  return nb::make_tuple(lo, hi);
}

constexpr const char* kBounds =
    "(lo, hi) (nv,) for the step from q after qdot_previous (zero before the first step) "
    "[m/s or rad/s], new arrays";

}  // namespace

void bind_limits(nb::module_& m) {
  nb::class_<PositionLimits>(m, "PositionLimits",
                            "finite position limits: velocity row v_index[i] limits q entry "
                            "q_index[i] to [lower[i], upper[i]]")
      .def("__init__",
           [](PositionLimits* limits, std::vector<int> q_index, std::vector<int> v_index,
              VectorXd lower, VectorXd upper) {
             new (limits) PositionLimits{std::move(q_index), std::move(v_index),
                                         std::move(lower), std::move(upper)};
           },
           nb::arg("q_index"), nb::arg("v_index"), nb::arg("lower"), nb::arg("upper"));
  nb::class_<BoxLimit>(m, "BoxLimit", "a box limit the core computes");
  nb::class_<RowLimit>(m, "RowLimit", "an inequality limit the core computes")
      .def_ro("n_rows", &RowLimit::n_rows);
  nb::class_<VelocityLimit, BoxLimit>(m, "VelocityLimit",
                                      "qd_min <= qd <= qd_max, the same every step")
      .def(nb::init<VectorXd, VectorXd>(), nb::arg("qdot_min"), nb::arg("qdot_max"))
      .def_ro("qdot_min", &VelocityLimit::qdot_min, "(nv,) [m/s or rad/s]")
      .def_ro("qdot_max", &VelocityLimit::qdot_max, "(nv,) [m/s or rad/s]")
      .def("bounds", &bounds_of<VelocityLimit>, nb::arg("q"), nb::arg("qdot_previous"),
           nb::arg("dt"), kBounds);
  nb::class_<PositionLimit, BoxLimit>(
      m, "PositionLimit",
      "gain (q_lo - q) / dt <= qd <= gain (q_hi - q) / dt on the rows with finite position "
      "limits")
      .def(nb::init<PositionLimits, int, double>(), nb::arg("limits"), nb::arg("nv"),
           nb::arg("gain"))
      .def_ro("gain", &PositionLimit::gain, "the share of the way to a limit one step may go")
      .def("bounds", &bounds_of<PositionLimit>, nb::arg("q"), nb::arg("qdot_previous"),
           nb::arg("dt"), kBounds);
  nb::class_<AccelerationLimit, BoxLimit>(
      m, "AccelerationLimit",
      "|qd - qd_prev| <= qddot_max dt, and the braking bound toward the position limits "
      "(as PositionLimit's) enforced with position_gain")
      .def(nb::init<VectorXd, PositionLimits, double>(), nb::arg("qddot_max"),
           nb::arg("limits"), nb::arg("position_gain"))
      .def_ro("qddot_max", &AccelerationLimit::qddot_max, "(nv,) [rad/s^2 or m/s^2]")
      .def_ro("position_gain", &AccelerationLimit::position_gain)
      .def("bounds", &bounds_of<AccelerationLimit>, nb::arg("q"), nb::arg("qdot_previous"),
           nb::arg("dt"), kBounds);
  nb::class_<TorqueLimit, RowLimit>(
      m, "TorqueLimit",
      "-1 <= tau_i / bound_i <= 1 with tau = D (qd - qd_prev) / dt + h(q, qd_prev), a row per "
      "joint of ``joints``")
      .def(nb::init<std::vector<int>, VectorXd>(), nb::arg("joints"), nb::arg("bound"))
      .def_ro("joints", &TorqueLimit::joints, "the rows' joints")
      .def_ro("bound", &TorqueLimit::bound, "[N m or N]")
      .def(
          "rows",
          [](TorqueLimit& limit, State& state, const VectorXd& previous, double dt) {
            const Eigen::Index nv = previous.size();
            MatrixXd C(limit.n_rows, nv);
            VectorXd l(limit.n_rows), u(limit.n_rows);
            limit.rows(state, previous, dt, C, l, u);
            return nb::make_tuple(C, l, u);
          },
          nb::arg("state"), nb::arg("qdot_previous"), nb::arg("dt"),
          "(C (n_rows, nv), l, u (n_rows,)) for the step from the state's q after "
          "qdot_previous, new arrays");
}

}  // namespace prrr
