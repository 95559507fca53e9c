// Analytic (methods.hpp): the closed form of min 1/2 qd^T W qd + c^T qd s.t. J qd = v
// (eq. 8-10, ERRATA sign), B = (J W^-1 J^T)^-1, G = W^-1 J^T B, qd = G v - (I - G J) W^-1 c,
// computed with two Cholesky solves (ClosedForm, proxqp.cpp). Near a singular configuration
// the eigenvalues of J W^-1 J^T are floored at singular_tol times the largest (damped least
// squares) and the step reports DAMPED. The box is not used.
#include <stdexcept>

#include "../methods.hpp"

namespace prrr {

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

}  // namespace prrr
