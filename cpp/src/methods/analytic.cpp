// prrr_pin.methods.analytic: the paper's closed form (eq. 8-10, ERRATA), which knows no limits.
#include "../proxqp.hpp"

namespace prrr {

namespace {

class Analytic : public Method {
 public:
  Analytic(int nv, int m, double singular_tol) : Method(nv), closed_form_(nv, m, singular_tol) {}
  const StepResult& solve(const Problem& p) override {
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

 private:
  ClosedForm closed_form_;
};

}  // namespace

std::unique_ptr<Method> analytic(int nv, int m, double singular_tol) {
  return std::make_unique<Analytic>(nv, m, singular_tol);
}

}  // namespace prrr
