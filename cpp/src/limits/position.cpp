// The position limits as a velocity box (prrr_pin.PositionLimit):
//   gain (q_lo - q) / dt <= qd <= gain (q_hi - q) / dt
// on the rows with finite position limits, gain the share of the way to a limit one step may go.
#include "../bindings.hpp"

namespace prrr {
namespace {

class PositionLimit : public Copyable<PositionLimit, BoxLimit> {
 public:
  PositionLimit(PositionLimits l, int nv, double g)
      : limits(std::move(l)), gain(g), q_of_row_(nv, 0), scaled_q_(nv) {
    for (size_t i = 0; i < limits.v_index.size(); ++i)
      q_of_row_[limits.v_index[i]] = limits.q_index[i];
  }

  void bounds(const VectorXd& q, const VectorXd&, double dt, VectorXd& lo,
              VectorXd& hi) override {
    if (dt != dt_) scale(dt);
    for (int i = 0; i < scaled_q_.size(); ++i) scaled_q_[i] = scale_ * q[q_of_row_[i]];
    lo = scaled_lower_ - scaled_q_;
    hi = scaled_upper_ - scaled_q_;
  }

  const PositionLimits limits;
  const double gain;

 private:
  void scale(double dt) {  // gain/dt times the limits, for steps of dt
    const int nv = static_cast<int>(q_of_row_.size());
    dt_ = dt;
    scale_ = gain / dt;
    scaled_lower_ = VectorXd::Constant(nv, -kInf);
    scaled_upper_ = VectorXd::Constant(nv, kInf);
    for (size_t i = 0; i < limits.v_index.size(); ++i) {
      scaled_lower_[limits.v_index[i]] = scale_ * limits.lower[i];
      scaled_upper_[limits.v_index[i]] = scale_ * limits.upper[i];
    }
  }
  std::vector<int> q_of_row_;
  double dt_ = 0.0, scale_ = 0.0;
  VectorXd scaled_lower_, scaled_upper_, scaled_q_;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<PositionLimit, BoxLimit>(
      m, "PositionLimit",
      "gain (q_lo - q) / dt <= qd <= gain (q_hi - q) / dt on the rows with finite position "
      "limits")
      .def(nb::init<PositionLimits, int, double>(), nb::arg("limits"), nb::arg("nv"),
           nb::arg("gain"))
      .def_ro("gain", &PositionLimit::gain, "the share of the way to a limit one step may go");
});

}  // namespace
}  // namespace prrr
