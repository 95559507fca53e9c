// The gravity potential's rate wp g(q)^T qd = wp dU/dt (prrr_pin.Potential, paper eq. 1):
// c part wp g(q).
#include "../bindings.hpp"

namespace prrr {
namespace {

class Potential : public Copyable<Potential, Term> {
 public:
  explicit Potential(double wp_) : wp(wp_) {}
  bool linear(State& state, double& r, const VectorXd*& b) override {
    r = wp;
    b = &state.g;
    return true;
  }
  double value(State& state, const VectorXd& qdot) override { return wp * state.g.dot(qdot); }
  const double wp;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<Potential, Term>(m, "Potential",
                              "the gravity potential's rate wp g(q)^T qd = wp dU/dt (paper eq. "
                              "1): c part wp g(q)")
      .def(nb::init<double>(), nb::arg("wp"))
      .def_ro("wp", &Potential::wp)
      .def("linear", &part_of<Potential, VectorXd, &Potential::linear>, nb::arg("state"),
           kLinear);
});

}  // namespace
}  // namespace prrr
