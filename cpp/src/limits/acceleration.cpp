// The acceleration limits (prrr_pin.AccelerationLimit; the derivation: its Python module):
// |qd - qd_prev| <= qddot_max dt, and toward each finite position limit the braking bound
//   v_brake(x) = a dt (sqrt(1/4 + 2 x / (a dt^2)) - 1/2),
// x the distance left less the margin c = a dt^2 / (2 g^2), g the position limit's gain.
#include <cmath>

#include "../bindings.hpp"

namespace prrr {
namespace {

class AccelerationLimit : public Copyable<AccelerationLimit, BoxLimit> {
 public:
  AccelerationLimit(VectorXd a, PositionLimits l, double g)
      : qddot_max(std::move(a)), limits(std::move(l)), position_gain(g),
        margin_steps_(1.0 / (2.0 * g * g)) {}

  void bounds(const VectorXd& q, const VectorXd& previous, double dt, VectorXd& lo,
              VectorXd& hi) override {
    lo = previous - qddot_max * dt;
    hi = previous + qddot_max * dt;
    for (size_t i = 0; i < limits.v_index.size(); ++i) {
      const int row = limits.v_index[i];
      const double qv = q[limits.q_index[i]], a = qddot_max[row];
      const double margin = margin_steps_ * a * dt * dt;
      const double ahead = std::max(limits.upper[i] - qv - margin, 0.0);  // room to brake
      const double behind = std::max(qv - limits.lower[i] - margin, 0.0);
      const double brake_up = a * dt * (std::sqrt(0.25 + 2.0 * ahead / (a * dt * dt)) - 0.5);
      const double brake_down = a * dt * (std::sqrt(0.25 + 2.0 * behind / (a * dt * dt)) - 0.5);
      const double high = std::max(std::min(hi[row], brake_up), lo[row]);
      lo[row] = std::min(std::max(lo[row], -brake_down), high);
      hi[row] = high;
    }
  }

  const VectorXd qddot_max;
  const PositionLimits limits;
  const double position_gain;

 private:
  const double margin_steps_;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<AccelerationLimit, BoxLimit>(
      m, "AccelerationLimit",
      "|qd - qd_prev| <= qddot_max dt, and the braking bound toward the position limits "
      "(as PositionLimit's) enforced with position_gain")
      .def(nb::init<VectorXd, PositionLimits, double>(), nb::arg("qddot_max"),
           nb::arg("limits"), nb::arg("position_gain"))
      .def_ro("qddot_max", &AccelerationLimit::qddot_max, "(nv,) [rad/s^2 or m/s^2]")
      .def_ro("position_gain", &AccelerationLimit::position_gain);
});

}  // namespace
}  // namespace prrr
