// A posture kept near, weight/2 |qd - gain (q_ref (-) q)|^2 (prrr_pin.Posture): W part
// weight I, c part -weight gain (q_ref (-) q), (-) the difference on the configuration manifold.
#include <pinocchio/algorithm/joint-configuration.hpp>

#include "../bindings.hpp"

namespace prrr {
namespace {

class Posture : public Copyable<Posture, Term> {
 public:
  Posture(VectorXd q, double w, double k) : q_ref(std::move(q)), weight(w), gain(k) {}
  bool quadratic(State& state, double& s, const MatrixXd*& A) override {
    s = weight;
    A = &state.identity;
    return true;
  }
  bool linear(State& state, double& r, const VectorXd*& b) override {
    back_ = pinocchio::difference(state.model, state.q, q_ref);  // q_ref (-) q
    r = -weight * gain;
    b = &back_;
    return true;
  }
  double value(State& state, const VectorXd& qdot) override {
    back_ = pinocchio::difference(state.model, state.q, q_ref);
    return 0.5 * weight * (qdot - gain * back_).squaredNorm();
  }
  const VectorXd q_ref;
  const double weight, gain;

 private:
  VectorXd back_;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<Posture, Term>(m, "Posture",
                            "weight/2 |qd - gain (q_ref (-) q)|^2: W part weight I, c part "
                            "-weight gain (q_ref (-) q)")
      .def(nb::init<VectorXd, double, double>(), nb::arg("q_ref"), nb::arg("weight"),
           nb::arg("gain"))
      .def_ro("q_ref", &Posture::q_ref, "(nq,) the posture kept near")
      .def_ro("weight", &Posture::weight)
      .def_ro("gain", &Posture::gain, "[1/s]")
      .def("quadratic", &part_of<Posture, MatrixXd, &Posture::quadratic>, nb::arg("state"),
           kQuadratic)
      .def("linear", &part_of<Posture, VectorXd, &Posture::linear>, nb::arg("state"), kLinear);
});

}  // namespace
}  // namespace prrr
