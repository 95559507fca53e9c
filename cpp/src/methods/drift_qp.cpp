// prrr_pin.methods.drift_qp: the tasks as weighted least-squares terms (eq. 33-38, ERRATA),
//   min 1/2 qd^T (W + J^T diag(w) J) qd + (c - J^T diag(w) v)^T qd  s.t.  box (and rows)
#include "../proxqp.hpp"

namespace prrr {

namespace {

class DriftQP : public Method {
 public:
  DriftQP(int nv, int m, int n_in, Exact exact)
      : Method(nv), qp_(nv, 0, n_in, true, true), guess_(nv), exact_(std::move(exact)),
        H_(nv, nv), g_(nv) {}

  const StepResult& solve(const Problem& p) override {
    const Rows* rows = p.rows();
    if (p.weight) {  // one weight for every row
      H_ = p.W;
      H_.noalias() += *p.weight * p.J.transpose() * p.J;
      g_ = p.c;
      g_.noalias() -= *p.weight * p.J.transpose() * p.v;
    } else {
      H_ = p.W;
      H_.noalias() += p.J.transpose() * p.weights.asDiagonal() * p.J;
      g_ = p.c;
      g_.noalias() -= p.J.transpose() * p.weights.cwiseProduct(p.v);
    }
    qp_.solver_time = 0.0;
    qp_.iterations = 0;
    if (qp_.try_unbounded) {  // from the last answer's active bounds (none: -H^-1 g)
      const auto start = std::chrono::steady_clock::now();
      auto found = guess_.solve(H_, g_, p.lower, p.upper, qp_.at_lower, qp_.at_upper);
      qp_.solver_time = seconds_since(start);
      if (found) result.qdot = *found;
      if (qp_.bypassed(found.has_value(), result.qdot, p.lower, p.upper, rows)) return answer();
    }
    if (qp_.solve(H_, g_, nullptr, nullptr, p.lower, p.upper, rows)) {
      result.qdot = qp_.x();
      return answer();
    }
    // proxsuite stopped short (a stiff H): the exact route decides
    const auto start = std::chrono::steady_clock::now();
    std::optional<VectorXd> qdot;
    if (!rows)
      qdot = exact_.box_least_squares(p.W, p.c, p.J, p.v, p.weights, p.lower, p.upper);
    else if (finite(H_) && finite(g_))
      qdot = exact_.active_set_qp(H_, g_, p.lower, p.upper, qp_.x(), nullptr, nullptr, rows);
    qp_.solver_time += seconds_since(start);
    result.solver_time = qp_.solver_time;
    result.iterations = qp_.iterations;
    if (!qdot) return failed();
    result.qdot = *qdot;
    return answer();
  }

 private:
  const StepResult& answer() {
    result.status = SOLVED;
    result.alpha = 1.0;
    result.solver_time = qp_.solver_time;
    result.iterations = qp_.iterations;
    return result;
  }
  ProxQP qp_;
  FaceGuess guess_;
  Exact exact_;
  MatrixXd H_;
  VectorXd g_;
};

}  // namespace

std::unique_ptr<Method> drift_qp(int nv, int m, int n_in, Exact exact) {
  return std::make_unique<DriftQP>(nv, m, n_in, std::move(exact));
}

}  // namespace prrr
