// prrr_pin.methods.bounded_qp: J qd = v in the box (eq. 28-32, ERRATA), and the scaling of a
// command the box cannot give whole.
#include "../proxqp.hpp"

namespace prrr {

namespace {

// prrr_pin.methods.bounded_qp._LargestScale: in z = (qd, alpha),
//   max alpha - eps (1/2 qd^T W qd + c^T qd)  s.t.  J qd = alpha v,  box,  0 <= alpha <= 1
class LargestScale {
 public:
  LargestScale(int nv, int m, int n_in, double eps = 1e-3)
      : qp(nv + 1, m, n_in, false), eps_(eps), H_(MatrixXd::Zero(nv + 1, nv + 1)),
        g_(VectorXd::Zero(nv + 1)), A_(MatrixXd::Zero(m, nv + 1)), b_(VectorXd::Zero(m)),
        lower_(VectorXd::Zero(nv + 1)), upper_(VectorXd::Ones(nv + 1)),
        C_(MatrixXd::Zero(n_in, nv + 1)) {
    g_[nv] = -1.0;
  }

  std::optional<std::pair<VectorXd, double>> solve(const MatrixXd& W, const VectorXd& c,
                                                   const MatrixXd& J, const VectorXd& v,
                                                   const VectorXd& lower, const VectorXd& upper,
                                                   const Rows* rows) {
    const int nv = static_cast<int>(W.rows());
    H_.topLeftCorner(nv, nv) = W * eps_;
    g_.head(nv) = c * eps_;
    A_.leftCols(nv) = J;
    A_.col(nv) = -v;
    lower_.head(nv) = lower;
    upper_.head(nv) = upper;
    std::optional<Rows> scaled;
    if (rows) {
      C_.leftCols(nv) = rows->C;  // [C, 0]: the rows do not scale with alpha
      scaled.emplace(Rows{C_, rows->l, rows->u});
    }
    // feasible by construction where the box and the rows hold zero
    const VectorXd zero = VectorXd::Zero(nv);
    const bool holds_zero = within(zero, lower, upper) &&
                            (!rows || within(VectorXd::Zero(rows->l.size()), rows->l, rows->u));
    qp.set_primal_infeasibility(holds_zero ? 0.0 : 1e-12);
    if (!qp.solve(H_, g_, &A_, &b_, lower_, upper_, scaled ? &*scaled : nullptr))
      return std::nullopt;
    VectorXd z = qp.x();
    if (!rows) {  // exact on the face proxsuite's answer lies on
      const auto start = std::chrono::steady_clock::now();
      const Mask none = Mask::Constant(nv + 1, false);
      auto exact = least_energy_on_face(H_, g_, A_, b_, lower_, upper_, z, none, none);
      qp.solver_time += seconds_since(start);
      if (exact) z = *exact;
    }
    return std::make_pair(VectorXd(z.head(nv)), z[nv]);
  }
  ProxQP qp;

 private:
  const double eps_;
  MatrixXd H_;
  VectorXd g_;
  MatrixXd A_;
  VectorXd b_, lower_, upper_;
  MatrixXd C_;
};

class BoundedQP : public Method {
 public:
  BoundedQP(int nv, int m, int n_in, bool smooth, Exact exact)
      : Method(nv), smooth_(smooth), qp_(nv, m, n_in), scaling_(nv, m, n_in),
        exact_(std::move(exact)) {}

  const StepResult& solve(const Problem& p) override {
    ProxQP &qp = qp_.qp, &scaling = scaling_.qp;
    qp.solver_time = scaling.solver_time = 0.0;
    qp.iterations = scaling.iterations = 0;
    const Rows* rows = p.rows();
    auto qdot = qp_.solve(p.W, p.c, p.J, p.v, p.lower, p.upper, rows);
    double alpha = 1.0;
    if (qdot) {
      scaling_stalls_ = false;
    } else {
      std::optional<std::pair<VectorXd, double>> scaled;
      if (smooth_ && !scaling_stalls_) {
        scaled = scaling_.solve(p.W, p.c, p.J, p.v, p.lower, p.upper, rows);
        scaling_stalls_ = !scaled;
      }
      if (!scaled) scaled = exact_scaling(p, rows);
      if (scaled) {
        qdot = std::move(scaled->first);
        alpha = scaled->second;
      }
    }
    result.solver_time = qp.solver_time + scaling.solver_time;
    result.iterations = qp.iterations + scaling.iterations;
    if (!qdot) return failed();
    // alpha = 1: proxsuite's infeasibility test fired on a feasible problem, whose optimum this is
    const bool whole = alpha >= 1.0 - 1e-9;
    result.qdot = *qdot;
    result.alpha = whole ? 1.0 : alpha;
    result.status = whole ? SOLVED : SCALED;
    return result;
  }

 private:
  // the largest alpha by a linear program (HiGHS, in Python), then the least energy there
  std::optional<std::pair<VectorXd, double>> exact_scaling(const Problem& p, const Rows* rows) {
    if (!finite(p.W) || !finite(p.c) || !finite(p.J) || !finite(p.v)) return std::nullopt;
    const auto start = std::chrono::steady_clock::now();
    auto found = exact_.largest_scale(p.J, p.v, p.lower, p.upper, rows);
    qp_.qp.solver_time += seconds_since(start);
    if (!found) return std::nullopt;
    const VectorXd scaled_v = found->second * p.v;
    auto least = qp_.solve(p.W, p.c, p.J, scaled_v, p.lower, p.upper, rows, true);
    if (least) found->first = std::move(*least);
    return found;
  }
  const bool smooth_;
  EqualityQP qp_;
  LargestScale scaling_;
  Exact exact_;
  // whether the scaling QP stopped short since the last step solved as posed
  bool scaling_stalls_ = false;
};

}  // namespace

std::unique_ptr<Method> bounded_qp(int nv, int m, int n_in, bool smooth, Exact exact) {
  return std::make_unique<BoundedQP>(nv, m, n_in, smooth, std::move(exact));
}

}  // namespace prrr
