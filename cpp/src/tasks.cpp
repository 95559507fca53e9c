// The built-in tasks: a frame's position and a frame's orientation.
#include <pinocchio/spatial.hpp>

#include "core.hpp"

namespace prrr {

Task::Task(int n, VectorXd k, double w) : n_rows(n), gain(std::move(k)), weight(w) {}

void TableTask::set_reference(RowMatrix first, RowMatrix second) {
  first_ = std::move(first);
  second_ = std::move(second);
}

FramePosition::FramePosition(int frame, std::vector<int> a, VectorXd gain, double weight)
    : TableTask(static_cast<int>(a.size()), std::move(gain), weight), frame_id(frame),
      axes(std::move(a)) {}

void FramePosition::compute_at(State& state, Row x_des, Row xdot_des, Eigen::Ref<VectorXd> e,
                               Eigen::Ref<MatrixXd> J, Eigen::Ref<VectorXd> ff) {
  const auto& x = state.placement(frame_id).translation();
  const Matrix6x& J6 = state.jacobian(frame_id);
  for (int r = 0; r < n_rows; ++r) {
    e[r] = x[axes[r]] - x_des[r];
    J.row(r) = J6.row(axes[r]);
    ff[r] = xdot_des[r];
  }
}

FrameOrientation::FrameOrientation(int frame, VectorXd gain, double weight)
    : TableTask(3, std::move(gain), weight), frame_id(frame) {}

void FrameOrientation::compute_at(State& state, Row R_row, Row w_row, Eigen::Ref<VectorXd> e,
                                  Eigen::Ref<MatrixXd> J, Eigen::Ref<VectorXd> ff) {
  using Matrix3 = Eigen::Matrix3d;
  const Matrix3& R = state.placement(frame_id).rotation();
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_des(R_row.data());
  const Eigen::Vector3d w_des = w_row.transpose();
  const Matrix3 R_err = R_des.transpose() * R;
  Matrix3 Jlog;
  pinocchio::Jlog3(R_err, Jlog);
  e = pinocchio::log3(R_err);
  J.noalias() = Jlog * (R.transpose() * state.jacobian(frame_id).bottomRows<3>());
  ff.noalias() = Jlog * (R_err.transpose() * w_des);
}

}  // namespace prrr
