// The motors' Joule losses, wl sum_i r_i tau_i(qd)^2 (prrr_pin.Losses), with the step's torque
// linear in qd as the torque rows take it, tau = D (qd - qd_prev) / dt + h(q, qd_prev):
// W part 2 wl / dt^2 D R D, c part 2 wl / dt D R (h - D qd_prev / dt), R = diag(r).
#include "../bindings.hpp"

namespace prrr {
namespace {

class Losses : public Copyable<Losses, Term> {
 public:
  Losses(VectorXd r_, double wl_) : r(std::move(r_)), wl(wl_) {}
  bool quadratic(State& state, double& s, const MatrixXd*& A) override {
    DRD_.noalias() = state.D * r.asDiagonal() * state.D;
    s = 2.0 * wl / (state.dt * state.dt);
    A = &DRD_;
    return true;
  }
  bool linear(State& state, double& scale, const VectorXd*& b) override {
    // the torque at qd = 0: h - D qd_prev / dt
    offset_ = state.nonlinear_effects(state.qdot_previous);
    offset_.noalias() -= state.D * state.qdot_previous / state.dt;
    DRo_.noalias() = state.D * r.cwiseProduct(offset_);
    scale = 2.0 * wl / state.dt;
    b = &DRo_;
    return true;
  }
  // wl sum_i r_i tau_i^2 at the step's torque tau = D (qd - qd_prev) / dt + h(q, qd_prev)
  double value(State& state, const VectorXd& qdot) override {
    offset_ = state.nonlinear_effects(state.qdot_previous);
    offset_.noalias() += state.D * ((qdot - state.qdot_previous) / state.dt);
    return wl * r.dot(offset_.cwiseAbs2());
  }
  const VectorXd r;  // [1/(N m)^2 or 1/N^2]
  const double wl;

 private:
  MatrixXd DRD_;
  VectorXd offset_, DRo_;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<Losses, Term>(m, "Losses",
                           "wl sum_i r_i tau_i(qd)^2, tau = D (qd - qd_prev) / dt + h(q, "
                           "qd_prev): W part 2 wl / dt^2 D R D, c part 2 wl / dt D R (h - D "
                           "qd_prev / dt)")
      .def(nb::init<VectorXd, double>(), nb::arg("r"), nb::arg("wl"))
      .def_ro("r", &Losses::r, "(nv,) each joint's weight [1/(N m)^2 or 1/N^2]")
      .def_ro("wl", &Losses::wl)
      .def("quadratic", &part_of<Losses, MatrixXd, &Losses::quadratic>, nb::arg("state"),
           kQuadratic)
      .def("linear", &part_of<Losses, VectorXd, &Losses::linear>, nb::arg("state"), kLinear);
});

}  // namespace
}  // namespace prrr
