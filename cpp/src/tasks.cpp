// prrr_pin.tasks.frame_position and prrr_pin.tasks.frame_orientation.
#include <pinocchio/spatial.hpp>

#include "core.hpp"

namespace prrr {

Task::Task(int n, VectorXd k, double w) : n_rows(n), gain(std::move(k)), weight(w) {}

void Task::set_reference(RowMatrix first, RowMatrix second) {
  first_ = std::move(first);
  second_ = std::move(second);
}

namespace {

// e = x(q) - x_d,  J_e = the frame Jacobian's linear rows on the axes,  ff = xd_d
class FramePosition : public Task {
 public:
  FramePosition(int frame, std::vector<int> axes, VectorXd gain, double weight)
      : Task(static_cast<int>(axes.size()), std::move(gain), weight), frame_(frame),
        axes_(std::move(axes)) {}

  void compute(State& state, int i, Eigen::Ref<VectorXd> e, Eigen::Ref<MatrixXd> J,
               Eigen::Ref<VectorXd> ff) override {
    const auto& x = state.placement(frame_).translation();
    const Matrix6x& J6 = state.jacobian(frame_);
    for (int r = 0; r < n_rows; ++r) {
      e[r] = x[axes_[r]] - first_(i, r);
      J.row(r) = J6.row(axes_[r]);
      ff[r] = second_(i, r);
    }
  }

 private:
  const int frame_;
  const std::vector<int> axes_;
};

// e = log3(R_d^T R),  J_e = Jlog3(R_d^T R) R^T J_w,  ff = Jlog3(R_d^T R) R^T R_d w_d
class FrameOrientation : public Task {
 public:
  FrameOrientation(int frame, VectorXd gain, double weight)
      : Task(3, std::move(gain), weight), frame_(frame) {}

  void compute(State& state, int i, Eigen::Ref<VectorXd> e, Eigen::Ref<MatrixXd> J,
               Eigen::Ref<VectorXd> ff) override {
    using Matrix3 = Eigen::Matrix3d;
    const Matrix3& R = state.placement(frame_).rotation();
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_des(&first_(i, 0));
    const Eigen::Map<const Eigen::Vector3d> w_des(&second_(i, 0));
    const Matrix3 R_err = R_des.transpose() * R;
    Matrix3 Jlog;
    pinocchio::Jlog3(R_err, Jlog);
    e = pinocchio::log3(R_err);
    J.noalias() = Jlog * (R.transpose() * state.jacobian(frame_).bottomRows<3>());
    ff.noalias() = Jlog * (R_err.transpose() * w_des);
  }

 private:
  const int frame_;
};

}  // namespace

std::unique_ptr<Task> frame_position(int frame, std::vector<int> axes, VectorXd gain,
                                     double weight) {
  return std::make_unique<FramePosition>(frame, std::move(axes), std::move(gain), weight);
}

std::unique_ptr<Task> frame_orientation(int frame, VectorXd gain, double weight) {
  return std::make_unique<FrameOrientation>(frame, std::move(gain), weight);
}

}  // namespace prrr
