// BoundedQP: min 1/2 qd^T W qd + c^T qd s.t. J qd = v, lower <= qd <= upper
// (eq. 28-32, ERRATA). Where no qd in the box gives J qd = v (proxsuite reports it), the command
// is scaled along its own direction and the step reports SCALED with the alpha applied: the
// task direction is kept and the arm slows down. Two policies:
// - smooth: alpha and qd from one QP (LargestScale), max alpha - eps E(qd) s.t. J qd = alpha v
//   in the box, E the objective, eps = 1e-3; its shortfall from the largest feasible alpha* is
//   bounded step by step, alpha* - alpha <= eps (E*(alpha*) - E(qd));
// - exact: alpha* by a linear program (HiGHS), then the least energy at alpha* (on the paper's
//   bounded circle it switches faces of the box from step to step, README: measured).
// Where proxsuite stops short on the smooth QP the exact route settles that step, so a step
// reports FAILED only when no alpha has a solution in the box.
#include <nanobind/stl/string.h>

#include "../bindings.hpp"
#include "../proxqp.hpp"

namespace prrr {
namespace {

// bounded_qp's scaling QP in z = (qd, alpha),
//   max alpha - eps (1/2 qd^T W qd + c^T qd)  s.t.  J qd = alpha v,  box,  0 <= alpha <= 1
class LargestScale {
 public:
  LargestScale(int nv, int m, int n_in, double eps = 1e-3);
  std::optional<std::pair<VectorXd, double>> solve(const MatrixXd& W, const VectorXd& c,
                                                   const MatrixXd& J, const VectorXd& v,
                                                   const VectorXd& lower, const VectorXd& upper,
                                                   const Rows* rows);
  ProxQP qp;

 private:
  const double eps_;
  MatrixXd H_;
  VectorXd g_;
  MatrixXd A_;
  VectorXd b_, lower_, upper_;
  MatrixXd C_;
};

// J qd = v in the box (eq. 28-32, ERRATA); where the box cannot give v whole, v scaled along
// its own direction (``smooth``: one QP weighing the share of v against the energy; else the
// largest share first, by a linear program)
class BoundedQP : public Method {
 public:
  BoundedQP(int nv, int m, int n_in, bool smooth, Exact exact);
  const StepResult& solve(const Problem& p) override;
  std::unique_ptr<Method> fresh() const override;
  // whether the last step's optimum without the box lay inside it (proxsuite skipped)
  bool inside_box() const { return qp_.qp.inside_box; }
  const bool smooth;

 private:
  std::optional<std::pair<VectorXd, double>> exact_scaling(const Problem& p, const Rows* rows);
  EqualityQP qp_;
  LargestScale scaling_;
  Exact exact_;
  // whether the scaling QP stopped short since the last step solved as posed
  bool scaling_stalls_ = false;
};

// The energy term must not be too small: at eps = 1e-6 the solver hopped between equally good
// box corners from one step to the next (joint-velocity total variation 1995 on the paper's
// bounded circle), at 1e-3 it did not (21) and tracking changed by 1e-4 m. qd = 0, alpha = 0
// is feasible whenever the box holds zero, so the problem always has a solution then.
// proxsuite's answer is made exact on its face of the box (least_energy_on_face, W and c those
// of z, J qd = w the rows [J, -v] z = 0); with general inequality rows the solver's answer
// stands.
LargestScale::LargestScale(int nv, int m, int n_in, double eps)
    : qp(nv + 1, m, n_in, false), eps_(eps), H_(MatrixXd::Zero(nv + 1, nv + 1)),
      g_(VectorXd::Zero(nv + 1)), A_(MatrixXd::Zero(m, nv + 1)), b_(VectorXd::Zero(m)),
      lower_(VectorXd::Zero(nv + 1)), upper_(VectorXd::Ones(nv + 1)),
      C_(MatrixXd::Zero(n_in, nv + 1)) {
  g_[nv] = -1.0;
}

std::optional<std::pair<VectorXd, double>> LargestScale::solve(
    const MatrixXd& W, const VectorXd& c, const MatrixXd& J, const VectorXd& v,
    const VectorXd& lower, const VectorXd& upper, const Rows* rows) {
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

BoundedQP::BoundedQP(int nv, int m, int n_in, bool smooth, Exact exact)
    : Method(nv, m, n_in), smooth(smooth), qp_(nv, m, n_in), scaling_(nv, m, n_in),
      exact_(std::move(exact)) {}

std::unique_ptr<Method> BoundedQP::fresh() const {
  return std::make_unique<BoundedQP>(nv, m, n_in, smooth, exact_);
}

const StepResult& BoundedQP::solve(const Problem& p) {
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
    if (smooth && !scaling_stalls_) {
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

std::optional<std::pair<VectorXd, double>> BoundedQP::exact_scaling(const Problem& p,
                                                                   const Rows* rows) {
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

const Bound python_face([](nb::module_& m) {
  nb::class_<BoundedQP, Method>(m, "BoundedQP", "J qd = v in the box, scaled where the box "
                                                "cannot give v whole (eq. 28-32, ERRATA)")
      .def("__init__",
           [](BoundedQP* method, int nv, int m_, int n_in, const std::string& scaling) {
             if (scaling != "smooth" && scaling != "exact")
               throw std::invalid_argument("scaling must be 'smooth' or 'exact', got '" +
                                           scaling + "'");
             new (method) BoundedQP(nv, m_, n_in, scaling == "smooth", exact_routes());
           },
           nb::arg("nv"), nb::arg("m"), nb::arg("n_in") = 0, nb::arg("scaling") = "smooth")
      .def_prop_ro("scaling",
                   [](const BoundedQP& method) { return method.smooth ? "smooth" : "exact"; })
      .def_prop_ro("inside_box", &BoundedQP::inside_box, kInsideBox);
});

}  // namespace
}  // namespace prrr
