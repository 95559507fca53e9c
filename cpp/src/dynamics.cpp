// After the step loop, along recorded steps: the energy account's kinetic and potential energy,
// generalized gravity and inverse dynamics; the replay's world poses of the joints and a frame.
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "core.hpp"

namespace prrr {

Dynamics::Dynamics(pinocchio::Model m) : model(std::move(m)), data_(model) {}

void Dynamics::along(const Eigen::Ref<const RowMatrix>& q, const Eigen::Ref<const RowMatrix>& qdot,
                     const Eigen::Ref<const RowMatrix>& velocity,
                     const Eigen::Ref<const RowMatrix>& acceleration, Eigen::Ref<VectorXd> T,
                     Eigen::Ref<VectorXd> U, Eigen::Ref<RowMatrix> g, Eigen::Ref<RowMatrix> tau) {
  for (Eigen::Index k = 0; k < qdot.rows(); ++k) {
    const auto q_k = q.row(k).transpose();
    T[k] = pinocchio::computeKineticEnergy(model, data_, q_k, qdot.row(k).transpose());
    U[k] = pinocchio::computePotentialEnergy(model, data_);  // from those placements
    g.row(k) = pinocchio::computeGeneralizedGravity(model, data_, q_k).transpose();
    tau.row(k) = pinocchio::rnea(model, data_, q_k, velocity.row(k).transpose(),
                                 acceleration.row(k).transpose()).transpose();
  }
}

void Dynamics::poses_along(const Eigen::Ref<const RowMatrix>& q, int frame_id,
                           Eigen::Ref<RowMatrix> joints, Eigen::Ref<RowMatrix> frame) {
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
  }
}

}  // namespace prrr
