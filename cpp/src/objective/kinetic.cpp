// The kinetic term wk/2 qd^T D(q) qd (prrr_pin.Kinetic, paper eq. 1): W part wk D(q), or wk I
// with the identity metric (the paper's case 1).
#include "../bindings.hpp"

namespace prrr {
namespace {

class Kinetic : public Copyable<Kinetic, Term> {
 public:
  Kinetic(double wk_, bool mass) : wk(wk_), mass_metric(mass) {}
  bool quadratic(State& state, double& s, const MatrixXd*& A) override {
    s = wk;
    A = mass_metric ? &state.D : &state.identity;
    return true;
  }
  double value(State& state, const VectorXd& qdot) override {
    return 0.5 * wk * (mass_metric ? qdot.dot(state.D * qdot) : qdot.squaredNorm());
  }
  const double wk;
  const bool mass_metric;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<Kinetic, Term>(m, "Kinetic",
                            "the kinetic term wk/2 qd^T D(q) qd (paper eq. 1): W part wk D(q), "
                            "or wk I with the identity metric (the paper's case 1)")
      .def(nb::init<double, bool>(), nb::arg("wk"), nb::arg("mass_metric"))
      .def_ro("wk", &Kinetic::wk)
      .def_ro("mass_metric", &Kinetic::mass_metric, "D(q) as the metric, else I")
      .def("quadratic", &part_of<Kinetic, MatrixXd, &Kinetic::quadratic>, nb::arg("state"),
           kQuadratic);
});

}  // namespace
}  // namespace prrr
