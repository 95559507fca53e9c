// The robot's model, given by Python as Pinocchio's serialized archive (pin.Model.saveToString):
// any model crosses, read from a URDF, example-robot-data or built in a script, locked joints
// already removed. The one translation unit that includes Pinocchio's serialization (the heavy
// one to compile; the others do not change when it does not).
#include <pinocchio/serialization.hpp>

#include "core.hpp"

namespace prrr {

pinocchio::Model load_model(const std::string& archive) {
  pinocchio::Model model;
  model.loadFromString(archive);
  return model;
}

}  // namespace prrr
