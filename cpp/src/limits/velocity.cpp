// The joint velocity limits qd_min <= qd <= qd_max, the same every step [m/s or rad/s]
// (prrr_pin.VelocityLimit).
#include "../bindings.hpp"

namespace prrr {
namespace {

class VelocityLimit : public Copyable<VelocityLimit, BoxLimit> {
 public:
  VelocityLimit(VectorXd low, VectorXd high)
      : qdot_min(std::move(low)), qdot_max(std::move(high)) {}
  void bounds(const VectorXd&, const VectorXd&, double, VectorXd& lo, VectorXd& hi) override {
    lo = qdot_min;
    hi = qdot_max;
  }
  const VectorXd qdot_min, qdot_max;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<VelocityLimit, BoxLimit>(m, "VelocityLimit",
                                      "qd_min <= qd <= qd_max, the same every step")
      .def(nb::init<VectorXd, VectorXd>(), nb::arg("qdot_min"), nb::arg("qdot_max"))
      .def_ro("qdot_min", &VelocityLimit::qdot_min, "(nv,) [m/s or rad/s]")
      .def_ro("qdot_max", &VelocityLimit::qdot_max, "(nv,) [m/s or rad/s]");
});

}  // namespace
}  // namespace prrr
