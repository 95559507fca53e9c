// prrr_pin.limits: the velocity, position and acceleration limits (box), the torque limit (rows).
#include <cmath>


#include "core.hpp"

namespace prrr {

namespace {

// prrr_pin.limits.velocity: qd_min <= qd <= qd_max
class VelocityLimit : public BoxLimit {
 public:
  VelocityLimit(VectorXd low, VectorXd high) : low_(std::move(low)), high_(std::move(high)) {}
  void bounds(const VectorXd&, const VectorXd&, double, VectorXd& lo, VectorXd& hi) override {
    lo = low_;
    hi = high_;
  }

 private:
  const VectorXd low_, high_;
};

// prrr_pin.limits.position: gain (q_lo - q) / dt <= qd <= gain (q_hi - q) / dt
class PositionLimit : public BoxLimit {
 public:
  PositionLimit(const PositionLimits& limits, int nv, double gain)
      : limits_(limits), gain_(gain), q_of_row_(nv, 0), scaled_q_(nv) {
    for (size_t i = 0; i < limits.v_index.size(); ++i) q_of_row_[limits.v_index[i]] = limits.q_index[i];
  }
  void bounds(const VectorXd& q, const VectorXd&, double dt, VectorXd& lo, VectorXd& hi) override {
    if (dt != dt_) scale(dt);
    for (int i = 0; i < scaled_q_.size(); ++i) scaled_q_[i] = scale_ * q[q_of_row_[i]];
    lo = scaled_lower_ - scaled_q_;
    hi = scaled_upper_ - scaled_q_;
  }

 private:
  void scale(double dt) {  // gain/dt times the limits, for steps of dt
    const int nv = static_cast<int>(q_of_row_.size());
    dt_ = dt;
    scale_ = gain_ / dt;
    scaled_lower_ = VectorXd::Constant(nv, -kInf);
    scaled_upper_ = VectorXd::Constant(nv, kInf);
    for (size_t i = 0; i < limits_.v_index.size(); ++i) {
      scaled_lower_[limits_.v_index[i]] = scale_ * limits_.lower[i];
      scaled_upper_[limits_.v_index[i]] = scale_ * limits_.upper[i];
    }
  }
  const PositionLimits limits_;
  const double gain_;
  std::vector<int> q_of_row_;
  double dt_ = 0.0, scale_ = 0.0;
  VectorXd scaled_lower_, scaled_upper_, scaled_q_;
};

// prrr_pin.limits.acceleration: |qd - qd_prev| <= a dt, and the braking bound toward the
// enforced position limits
class AccelerationLimit : public BoxLimit {
 public:
  AccelerationLimit(VectorXd qddot_max, PositionLimits limits, double position_gain)
      : qddot_max_(std::move(qddot_max)), limits_(std::move(limits)),
        margin_steps_(1.0 / (2.0 * position_gain * position_gain)) {}
  void bounds(const VectorXd& q, const VectorXd& previous, double dt, VectorXd& lo,
              VectorXd& hi) override {
    lo = previous - qddot_max_ * dt;
    hi = previous + qddot_max_ * dt;
    for (size_t i = 0; i < limits_.v_index.size(); ++i) {
      const int row = limits_.v_index[i];
      const double qv = q[limits_.q_index[i]], a = qddot_max_[row];
      const double margin = margin_steps_ * a * dt * dt;
      const double ahead = std::max(limits_.upper[i] - qv - margin, 0.0);
      const double behind = std::max(qv - limits_.lower[i] - margin, 0.0);
      const double brake_up = a * dt * (std::sqrt(0.25 + 2.0 * ahead / (a * dt * dt)) - 0.5);
      const double brake_down = a * dt * (std::sqrt(0.25 + 2.0 * behind / (a * dt * dt)) - 0.5);
      const double high = std::max(std::min(hi[row], brake_up), lo[row]);
      lo[row] = std::min(std::max(lo[row], -brake_down), high);
      hi[row] = high;
    }
  }

 private:
  const VectorXd qddot_max_;
  const PositionLimits limits_;
  const double margin_steps_;
};

// prrr_pin.limits.torque: -1 <= tau_i / bound_i <= 1 with tau = D (qd - qd_prev) / dt + h
class TorqueLimit : public RowLimit {
 public:
  TorqueLimit(std::vector<int> joints, VectorXd bound)
      : RowLimit(static_cast<int>(joints.size())), joints_(std::move(joints)),
        bound_(std::move(bound)) {}
  void rows(State& state, const VectorXd& previous, double dt, Eigen::Ref<MatrixXd> C,
            Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) override {
    const VectorXd& h = state.nonlinear_effects(previous);
    for (int r = 0; r < n_rows; ++r) {
      const int j = joints_[r];
      C.row(r) = state.D.row(j) / (dt * bound_[r]);
      const double shift = (state.D.row(j).dot(previous) / dt - h[j]) / bound_[r];
      l[r] = shift - 1.0;
      u[r] = shift + 1.0;
    }
  }

 private:
  const std::vector<int> joints_;
  const VectorXd bound_;
};

}  // namespace

std::unique_ptr<BoxLimit> velocity_limit(VectorXd qdot_min, VectorXd qdot_max) {
  return std::make_unique<VelocityLimit>(std::move(qdot_min), std::move(qdot_max));
}
std::unique_ptr<BoxLimit> position_limit(const PositionLimits& limits, int nv, double gain) {
  return std::make_unique<PositionLimit>(limits, nv, gain);
}
std::unique_ptr<BoxLimit> acceleration_limit(VectorXd qddot_max, PositionLimits limits,
                                             double position_gain) {
  return std::make_unique<AccelerationLimit>(std::move(qddot_max), std::move(limits),
                                             position_gain);
}
std::unique_ptr<RowLimit> torque_limit(std::vector<int> joints, VectorXd bound) {
  return std::make_unique<TorqueLimit>(std::move(joints), std::move(bound));
}

}  // namespace prrr
