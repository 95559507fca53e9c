// The kinematic state of one step: one Pinocchio pass at q, read by every part of the step.
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "core.hpp"

namespace prrr {

State::State(const pinocchio::Model& m)
    : model(m), data(m), q(VectorXd::Zero(m.nq)), g(VectorXd::Zero(m.nv)),
      D(MatrixXd::Zero(m.nv, m.nv)), identity(MatrixXd::Identity(m.nv, m.nv)),
      qdot_previous(VectorXd::Zero(m.nv)), placed_(m.nframes, -1),
      jacobians_(m.nframes, Matrix6x::Zero(6, m.nv)) {}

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
  pinocchio::computeJointJacobians(model, data, q);  // forward kinematics included
  pinocchio::crba(model, data, q);
  // crba fills the upper triangle; D is the whole symmetric matrix, as pin's Python returns it
  data.M.triangularView<Eigen::StrictlyLower>() =
      data.M.transpose().triangularView<Eigen::StrictlyLower>();
  D = data.M;
  g = pinocchio::computeGeneralizedGravity(model, data, q);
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

const Eigen::Vector3d& State::com() {
  com_jacobian();
  return data.com[0];
}

const Eigen::Matrix<double, 3, Eigen::Dynamic>& State::com_jacobian() {
  if (com_update_ != updates_) {
    // from the update's placements (its joint Jacobians recomputed alike, unchanged)
    pinocchio::jacobianCenterOfMass(model, data, false);
    com_update_ = updates_;
  }
  return data.Jcom;
}

}  // namespace prrr
