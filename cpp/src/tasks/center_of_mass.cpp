// The robot's centre of mass on chosen world axes (prrr_pin.CenterOfMass), a PointTask:
//   e = c(q) - c_d on the axes,  J_e = the rows of J_c = dc/dq (Pinocchio's),  ff = cd_d.
#include <nanobind/stl/vector.h>

#include "../bindings.hpp"

namespace prrr {
namespace {

class CenterOfMass : public Copyable<CenterOfMass, PointTask> {
 public:
  using Copyable::Copyable;

 protected:
  const Eigen::Vector3d& point(State& state) override { return state.com(); }
  Eigen::Ref<const MatrixXd> point_jacobian(State& state) override {
    return state.com_jacobian();
  }
};

const Bound python_face([](nb::module_& m) {
  nb::class_<CenterOfMass, TableTask>(
      m, "CenterOfMass",
      "the centre of mass on world axes ``axes`` (indices into x, y, z): e = c(q) - c_d, "
      "J_e = the rows of Pinocchio's centre-of-mass Jacobian, ff = cd_d")
      .def(nb::init<std::vector<int>, VectorXd, double>(), nb::arg("axes"), nb::arg("gain"),
           nb::arg("weight"))
      .def_ro("axes", &CenterOfMass::axes);
});

}  // namespace
}  // namespace prrr
