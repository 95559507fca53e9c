// The box limits (velocity, position, acceleration) and the row limit (torque).
#include <cmath>

#include "core.hpp"

namespace prrr {

VelocityLimit::VelocityLimit(VectorXd low, VectorXd high)
    : qdot_min(std::move(low)), qdot_max(std::move(high)) {}

void VelocityLimit::bounds(const VectorXd&, const VectorXd&, double, VectorXd& lo,
                           VectorXd& hi) {
  lo = qdot_min;
  hi = qdot_max;
}

PositionLimit::PositionLimit(PositionLimits l, int nv, double g)
    : limits(std::move(l)), gain(g), q_of_row_(nv, 0), scaled_q_(nv) {
  for (size_t i = 0; i < limits.v_index.size(); ++i)
    q_of_row_[limits.v_index[i]] = limits.q_index[i];
}

void PositionLimit::bounds(const VectorXd& q, const VectorXd&, double dt, VectorXd& lo,
                           VectorXd& hi) {
  if (dt != dt_) scale(dt);
  for (int i = 0; i < scaled_q_.size(); ++i) scaled_q_[i] = scale_ * q[q_of_row_[i]];
  lo = scaled_lower_ - scaled_q_;
  hi = scaled_upper_ - scaled_q_;
}

void PositionLimit::scale(double dt) {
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

AccelerationLimit::AccelerationLimit(VectorXd a, PositionLimits l, double g)
    : qddot_max(std::move(a)), limits(std::move(l)), position_gain(g),
      margin_steps_(1.0 / (2.0 * g * g)) {}  // c = a dt^2 / (2 g^2)

void AccelerationLimit::bounds(const VectorXd& q, const VectorXd& previous, double dt,
                               VectorXd& lo, VectorXd& hi) {
  lo = previous - qddot_max * dt;
  hi = previous + qddot_max * dt;
  for (size_t i = 0; i < limits.v_index.size(); ++i) {
    const int row = limits.v_index[i];
    const double qv = q[limits.q_index[i]], a = qddot_max[row];
    const double margin = margin_steps_ * a * dt * dt;
    const double ahead = std::max(limits.upper[i] - qv - margin, 0.0);  // room left to brake
    const double behind = std::max(qv - limits.lower[i] - margin, 0.0);
    const double brake_up = a * dt * (std::sqrt(0.25 + 2.0 * ahead / (a * dt * dt)) - 0.5);
    const double brake_down = a * dt * (std::sqrt(0.25 + 2.0 * behind / (a * dt * dt)) - 0.5);
    const double high = std::max(std::min(hi[row], brake_up), lo[row]);
    lo[row] = std::min(std::max(lo[row], -brake_down), high);
    hi[row] = high;
  }
}

TorqueLimit::TorqueLimit(std::vector<int> j, VectorXd b)
    : RowLimit(static_cast<int>(j.size())), joints(std::move(j)), bound(std::move(b)) {}

void TorqueLimit::rows(State& state, const VectorXd& previous, double dt,
                       Eigen::Ref<MatrixXd> C, Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) {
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

}  // namespace prrr
