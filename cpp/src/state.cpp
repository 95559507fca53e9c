// The kinematic state of one step: one Pinocchio pass at q, read by every part of the step.
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "core.hpp"

namespace prrr {

State::State(const pinocchio::Model& m)
    : model(m), data(m), q(VectorXd::Zero(m.nq)), g(VectorXd::Zero(m.nv)),
      D(MatrixXd::Zero(m.nv, m.nv)), identity(MatrixXd::Identity(m.nv, m.nv)),
      qdot_previous(VectorXd::Zero(m.nv)), placed_(m.nframes, -1),
      jacobians_(m.nframes, Matrix6x::Zero(6, m.nv)), com_jacobian_(3, m.nv) {
  com_jacobian_.setZero();
}

State::State(std::shared_ptr<const pinocchio::Model> m) : State(*m) { owned_ = std::move(m); }

void State::set_step(const VectorXd& previous, double step_dt) {
  qdot_previous = previous;
  dt = step_dt;
}

const VectorXd& State::nonlinear_effects(const VectorXd& v) {
  return pinocchio::nonLinearEffects(model, data, q, v);
}

void State::update(const VectorXd& qk) {
  q = qk;
  ++updates_;
  // in the world's convention one pass gives it all: the forward pass places the joints and
  // fills their world Jacobians (data.J), the backward pass D(q) and the momentum matrix A_g,
  // whose linear rows are mass J_com (each subtree's inertia acting on its joints' columns)
  pinocchio::crba(model, data, q, pinocchio::Convention::WORLD);
  // crba fills the upper triangle; D is the whole symmetric matrix, as pin's Python returns it
  D.triangularView<Eigen::Upper>() = data.M;
  D.triangularView<Eigen::StrictlyLower>() = data.M.transpose();
  const auto momentum = data.Ag.topRows<3>();
  com_jacobian_ = momentum / data.mass[0];
  // U = -mass g_0 . c, so g(q) = dU/dq = -(mass J_com)^T g_0
  g.noalias() = -(momentum.transpose() * model.gravity.linear());
}

void State::place(int frame) {
  if (placed_[frame] == updates_) return;
  pinocchio::updateFramePlacement(model, data, frame);
  Matrix6x& J = jacobians_[frame];
  J.setZero();
  pinocchio::getFrameJacobian(model, data, frame, pinocchio::LOCAL_WORLD_ALIGNED, J);
  placed_[frame] = updates_;
}

const pinocchio::SE3& State::placement(int frame) {
  place(frame);
  return data.oMf[frame];
}

const Matrix6x& State::jacobian(int frame) {
  place(frame);
  return jacobians_[frame];
}

const Eigen::Vector3d& State::com() const { return data.com[0]; }

const Eigen::Matrix<double, 3, Eigen::Dynamic>& State::com_jacobian() const {
  return com_jacobian_;
}

}  // namespace prrr
