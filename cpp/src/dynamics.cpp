// prrr_pin.robot.Robot.motion_dynamics: along recorded steps, the kinetic and potential
// energy, the generalized gravity and the inverse dynamics, Pinocchio's calls in the same order.
#include <pinocchio/algorithm/energy.hpp>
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

}  // namespace prrr
