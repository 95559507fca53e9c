// The torque limits as inequality rows (prrr_pin.TorqueLimit): -1 <= tau_i / bound_i <= 1 with
// the step's torque linear in qd, tau = D (qd - qd_prev) / dt + h(q, qd_prev), a row per joint.
#include <nanobind/stl/vector.h>

#include "../bindings.hpp"

namespace prrr {
namespace {

class TorqueLimit : public Copyable<TorqueLimit, RowLimit> {
 public:
  TorqueLimit(std::vector<int> j, VectorXd b)
      : Copyable(static_cast<int>(j.size())), joints(std::move(j)), bound(std::move(b)) {}

  void rows(State& state, const VectorXd& previous, double dt, Eigen::Ref<MatrixXd> C,
            Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) override {
    // each row divided by its bound: -1 <= C qd - shift <= 1 (unscaled, the rows of D / dt are
    // orders of magnitude above the box's and the solvers stopped short on feasible steps)
    const VectorXd& h = state.nonlinear_effects(previous);
    for (int r = 0; r < n_rows; ++r) {
      const int j = joints[r];
      C.row(r) = state.D.row(j) / (dt * bound[r]);
      const double shift = (state.D.row(j).dot(previous) / dt - h[j]) / bound[r];
      l[r] = shift - 1.0;
      u[r] = shift + 1.0;
    }
  }

  const std::vector<int> joints;  // the rows' joints
  const VectorXd bound;           // [N m or N]
};

const Bound python_face([](nb::module_& m) {
  nb::class_<TorqueLimit, RowLimit>(
      m, "TorqueLimit",
      "-1 <= tau_i / bound_i <= 1 with tau = D (qd - qd_prev) / dt + h(q, qd_prev), a row per "
      "joint of ``joints``")
      .def(nb::init<std::vector<int>, VectorXd>(), nb::arg("joints"), nb::arg("bound"))
      .def_ro("joints", &TorqueLimit::joints, "the rows' joints")
      .def_ro("bound", &TorqueLimit::bound, "[N m or N]");
});

}  // namespace
}  // namespace prrr
