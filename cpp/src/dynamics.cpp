// After the step loop, along recorded steps: the energy account's kinetic and potential energy,
// generalized gravity and inverse dynamics (the contact forces split off where contacts hold a
// free-flyer base); the replay's world poses of the joints, a frame and the centre of mass.
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "core.hpp"

namespace prrr {

Dynamics::Dynamics(pinocchio::Model m, std::vector<int> frames, bool flat)
    : model(std::move(m)), contact_frames(std::move(frames)), flat_contacts(flat), data_(model),
      Jc_(MatrixXd::Zero(static_cast<Eigen::Index>(contact_frames.size()) * (flat ? 6 : 3),
                         model.nv)),
      J6_(Matrix6x::Zero(6, model.nv)) {}

void Dynamics::states_along(const Eigen::Ref<const RowMatrix>& q,
                            const Eigen::Ref<const RowMatrix>& qdot, Eigen::Ref<VectorXd> T,
                            Eigen::Ref<VectorXd> U, Eigen::Ref<RowMatrix> g) {
  for (Eigen::Index k = 0; k < q.rows(); ++k) {
    const auto q_k = q.row(k).transpose();
    if (k == qdot.rows()) {  // the last sample: U alone
      pinocchio::forwardKinematics(model, data_, q_k);
    } else {
      T[k] = pinocchio::computeKineticEnergy(model, data_, q_k, qdot.row(k).transpose());
      g.row(k) = pinocchio::computeGeneralizedGravity(model, data_, q_k).transpose();
    }
    U[k] = pinocchio::computePotentialEnergy(model, data_);  // from those placements
  }
}

void Dynamics::account(const Eigen::Ref<const RowMatrix>& q,
                       const Eigen::Ref<const RowMatrix>& qdot,
                       const Eigen::Ref<const VectorXd>& qdot_previous, double dt,
                       Eigen::Ref<RowMatrix> tau, Eigen::Ref<VectorXd> power,
                       Eigen::Ref<RowMatrix> forces) {
  for (Eigen::Index k = 0; k < qdot.rows(); ++k) {
    const auto now = qdot.row(k).transpose();
    const auto before = k == 0 ? Eigen::Ref<const VectorXd>(qdot_previous)
                               : Eigen::Ref<const VectorXd>(qdot.row(k - 1).transpose());
    v_ = 0.5 * (before + now);
    a_ = (now - before) / dt;
    torque(k, q, v_, a_, tau, forces);
    power[k] = tau.row(k).transpose().dot(v_);
  }
}

void Dynamics::torque(Eigen::Index k, const Eigen::Ref<const RowMatrix>& q, const VectorXd& v,
                      const VectorXd& a, Eigen::Ref<RowMatrix> tau,
                      Eigen::Ref<RowMatrix> forces) {
  const int per = flat_contacts ? 6 : 3;
  const auto q_k = q.row(k).transpose();
  tau.row(k) = pinocchio::rnea(model, data_, q_k, v, a).transpose();
  if (contact_frames.empty()) return;
  pinocchio::computeJointJacobians(model, data_, q_k);
  for (size_t i = 0; i < contact_frames.size(); ++i) {
    J6_.setZero();
    pinocchio::getFrameJacobian(model, data_, contact_frames[i], pinocchio::LOCAL_WORLD_ALIGNED,
                                J6_);
    Jc_.middleRows(static_cast<Eigen::Index>(i) * per, per) = J6_.topRows(per);
  }
  base_rows_.compute(Jc_.leftCols<6>().transpose());
  f_ = base_rows_.solve(tau.row(k).head<6>().transpose());
  forces.row(k) = f_.transpose();
  tau.row(k) -= (Jc_.transpose() * f_).transpose();
}

void Dynamics::poses_along(const Eigen::Ref<const RowMatrix>& q, int frame_id,
                           Eigen::Ref<RowMatrix> joints, Eigen::Ref<RowMatrix> frame,
                           Eigen::Ref<RowMatrix> com) {
  // row k: the 4x4 homogeneous matrices one after the other, each row by row
  auto put = [](const pinocchio::SE3& pose, auto&& out) {
    const Eigen::Matrix4d M = pose.toHomogeneousMatrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) out(4 * r + c) = M(r, c);
  };
  for (Eigen::Index k = 0; k < q.rows(); ++k) {
    pinocchio::forwardKinematics(model, data_, q.row(k).transpose());
    for (int j = 0; j < model.njoints; ++j) put(data_.oMi[j], joints.row(k).segment(16 * j, 16));
    put(pinocchio::updateFramePlacement(model, data_, frame_id), frame.row(k));
    com.row(k) = pinocchio::centerOfMass(model, data_, pinocchio::POSITION, false).transpose();
  }
}

}  // namespace prrr
