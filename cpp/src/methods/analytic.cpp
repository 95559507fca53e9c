// Analytic: the closed form of min 1/2 qd^T W qd + c^T qd s.t. J qd = v
// (eq. 8-10, ERRATA sign), B = (J W^-1 J^T)^-1, G = W^-1 J^T B, qd = G v - (I - G J) W^-1 c,
// computed with two Cholesky solves (ClosedForm, proxqp.cpp). Near a singular configuration
// the eigenvalues of J W^-1 J^T are floored at singular_tol times the largest (damped least
// squares) and the step reports DAMPED. The box is not used.
#include <stdexcept>

#include "../bindings.hpp"
#include "../proxqp.hpp"

namespace prrr {
namespace {

// the paper's closed form (eq. 8-10, ERRATA), damped near a singular configuration; it knows
// no limits
class Analytic : public Method {
 public:
  Analytic(int nv, int m, double singular_tol = 1e-4, int n_in = 0);
  const StepResult& solve(const Problem& p) override;
  std::unique_ptr<Method> fresh() const override;
  const double singular_tol;

 private:
  ClosedForm closed_form_;
};

Analytic::Analytic(int nv, int m, double singular_tol, int n_in)
    : Method(nv, m, n_in), singular_tol(singular_tol), closed_form_(nv, m, singular_tol) {
  if (n_in) throw std::invalid_argument("analytic knows no limits: no inequality rows");
}

std::unique_ptr<Method> Analytic::fresh() const {
  return std::make_unique<Analytic>(nv, m, singular_tol, n_in);
}

const StepResult& Analytic::solve(const Problem& p) {
  Status status;
  result.solver_time = 0.0;
  result.iterations = 0;
  result.alpha = 1.0;
  auto qdot = closed_form_.solve(p.W, p.c, p.J, p.v, status, result.solver_time);
  if (!qdot) return failed();
  result.qdot = *qdot;
  result.status = status;
  return result;
}

const Bound python_face([](nb::module_& m) {
  nb::class_<Analytic, Method>(m, "Analytic", "the closed form (eq. 8-10, ERRATA), no limits")
      .def(nb::init<int, int, double, int>(), nb::arg("nv"), nb::arg("m"),
           nb::arg("singular_tol") = 1e-4, nb::arg("n_in") = 0)
      .def_ro("singular_tol", &Analytic::singular_tol,
              "the smallest eigenvalue of J W^-1 J^T allowed, relative to the largest");
});

}  // namespace
}  // namespace prrr
