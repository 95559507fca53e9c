// The robot's model, given by Python as Pinocchio's serialized archive (pin.Model.saveToString):
// any model crosses, read from a URDF, example-robot-data or built in a script, locked joints
// already removed. The one translation unit that includes Pinocchio's serialization (the heavy
// one to compile; the others do not change when it does not): the model's parts alone, since
// pinocchio/serialization.hpp also brings pin 4.0.0's constraints, which GCC 12 refuses (a
// static_assert(false) in a template).
#include <boost/serialization/map.hpp>
#include <boost/serialization/string.hpp>
#include <boost/serialization/utility.hpp>
#include <boost/serialization/variant.hpp>
#include <boost/serialization/vector.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization/archive.hpp>
#include <pinocchio/serialization/eigen.hpp>
#include <pinocchio/src/serialization/fwd.hxx>
#include <pinocchio/src/serialization/serializable.hxx>
#include <pinocchio/src/serialization/vector.hxx>
#include <pinocchio/src/serialization/symmetric3.hxx>
#include <pinocchio/src/serialization/se3.hxx>
#include <pinocchio/src/serialization/motion.hxx>
#include <pinocchio/src/serialization/inertia.hxx>
#include <pinocchio/src/serialization/joints-model.hxx>
#include <pinocchio/src/serialization/frame.hxx>
#include <pinocchio/src/serialization/model.hxx>

#include "core.hpp"

namespace prrr {

pinocchio::Model load_model(const std::string& archive) {
  pinocchio::Model model;
  model.loadFromString(archive);
  return model;
}

}  // namespace prrr
