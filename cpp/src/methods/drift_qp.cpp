// DriftQP: the tasks as least-squares terms, row r weighted by w_r (its task's
// weight), i.e. the objective plus sum_r w_r/2 (J_r qd - v_r)^2 (eq. 33-38, ERRATA). The weight
// sets how hard tracking is pushed against the objective terms: too small and gravity wins (the
// arm sags off the path), too large and the problem is stiff near singular configurations (the
// joint velocities chatter; README: the measured trade-off). H is positive definite: each step
// starts from the bounds active in the last answer and moves face by face to the optimum's
// (FaceGuess), proxsuite solving the step only where that does not settle (on the paper's
// circle, no step in 6283). In the box alone the problem always has a solution: where
// proxsuite stops short on it (a stiff H), bounded least squares (Exact) finds it; with general
// inequality rows, which may leave none, SLSQP is that route.
#include "../bindings.hpp"
#include "../proxqp.hpp"

namespace prrr {
namespace {

// the tasks as weighted least-squares terms (eq. 33-38, ERRATA),
//   min 1/2 qd^T (W + J^T diag(w) J) qd + (c - J^T diag(w) v)^T qd  s.t.  box (and rows)
class DriftQP : public Method {
 public:
  DriftQP(int nv, int m, int n_in, Exact exact);
  const StepResult& solve(const Problem& p) override;
  std::unique_ptr<Method> fresh() const override;
  // whether the last step's optimum without the box lay inside it (proxsuite skipped)
  bool inside_box() const { return qp_.inside_box; }

 private:
  const StepResult& answer();
  ProxQP qp_;
  FaceGuess guess_;
  Exact exact_;
  MatrixXd H_;
  VectorXd g_;
};

DriftQP::DriftQP(int nv, int m, int n_in, Exact exact)
    : Method(nv, m, n_in), qp_(nv, 0, n_in, true, true), guess_(nv), exact_(std::move(exact)),
      H_(nv, nv), g_(nv) {}

std::unique_ptr<Method> DriftQP::fresh() const {
  return std::make_unique<DriftQP>(nv, m, n_in, exact_);
}

const StepResult& DriftQP::solve(const Problem& p) {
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

const StepResult& DriftQP::answer() {
  result.status = SOLVED;
  result.alpha = 1.0;
  result.solver_time = qp_.solver_time;
  result.iterations = qp_.iterations;
  return result;
}

const Bound python_face([](nb::module_& m) {
  nb::class_<DriftQP, Method>(m, "DriftQP", "the tasks as weighted least squares in the box "
                                            "(eq. 33-38, ERRATA)")
      .def("__init__",
           [](DriftQP* method, int nv, int m_, int n_in) {
             new (method) DriftQP(nv, m_, n_in, exact_routes());
           },
           nb::arg("nv"), nb::arg("m"), nb::arg("n_in") = 0)
      .def_prop_ro("inside_box", &DriftQP::inside_box, kInsideBox);
});

}  // namespace
}  // namespace prrr
