// The robot's model, read from its URDF: the one translation unit that includes Pinocchio's
// parser (the heavy one to compile; the others do not change when it does not).
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include "core.hpp"

namespace prrr {

pinocchio::Model load_model(const std::string& urdf, const std::vector<int>& locked,
                            const VectorXd& q_full) {
  pinocchio::Model full;
  pinocchio::urdf::buildModel(urdf, full);
  if (locked.empty()) return full;
  std::vector<pinocchio::JointIndex> ids(locked.begin(), locked.end());
  return pinocchio::buildReducedModel(full, ids, q_full);
}

}  // namespace prrr
