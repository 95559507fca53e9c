// Prioritized: lexicographic, the task as closely as the box allows, then the
// least energy, with no weight to tune:
//   stage 1:  w = J qd1,  qd1 in argmin |J qd - v|^2  s.t.  lower <= qd <= upper
//   stage 2:  min 1/2 qd^T W qd + c^T qd  s.t.  J qd = w,  lower <= qd <= upper
// w is unique (the least-squares objective is strictly convex in J qd), and so is the answer
// (W > 0). Where J qd = v has a solution in the box, w = v and the answer is BoundedQP's; the
// step is tried that way first and reports SOLVED. Where not, it reports LIMITED: the smallest
// tracking residual the box allows. Stage 1 is a proxsuite QP (H = J^T J, semi-definite), with
// bounded least squares (BVLS, Exact) where proxsuite stops short; stage 2 has a solution
// (qd1), solved by proxsuite and, where it stops short, by SLSQP from qd1; qd1 itself where
// both stop short. Each stage's answer is then made exact on the face of the box it lies on
// (closest_on_face, least_energy_on_face): w lies on the boundary of what the box can give,
// where stage 2's answer moves by up to 1e-6 for a residual of 1e-11 in J qd = w, so a solver's
// tolerance would decide it (docs/benchmarks.md). With general inequality rows both stages take
// them, stage 1's exact route is SLSQP too, and the solvers' answers stand.
#include <cmath>

#include "../bindings.hpp"
#include "../proxqp.hpp"

namespace prrr {
namespace {

// the task as closely as the box allows (stage 1), then the least energy there (stage 2)
class Prioritized : public Method {
 public:
  Prioritized(int nv, int m, int n_in, Exact exact);
  const StepResult& solve(const Problem& p) override;
  std::unique_ptr<Method> fresh() const override;

 private:
  std::optional<VectorXd> closest_velocity(const Problem& p, const Rows* rows);
  EqualityQP energy_;
  ProxQP closest_;
  EqualityQP second_;
  Exact exact_;
  MatrixXd H_;
  VectorXd g_;
};

namespace {

struct Face {
  VectorXd qdot;
  Mask forced_lower, forced_upper;
};

// stage 1's answer ``start`` made exact on its face (the bounds it lies on to kMargin held
// first, settled): the free joints F moved the least that makes J qd the projection of v onto
// what they reach, qd_F += J_F^+ (v - J qd); the multipliers of the held bounds are the task
// gradient G = J^T (J qd - v), the same at every stage-1 optimum (it depends on w = J qd alone).
// forced: the held bounds with G nonzero, pushing into them (every qd in the box with J qd = w
// lies on them)
std::optional<Face> closest_on_face(const MatrixXd& J, const VectorXd& v, const VectorXd& lower,
                                    const VectorXd& upper, const VectorXd& start) {
  const double scale = J.cwiseAbs().maxCoeff();
  const double size =
      kFaceTol * (1.0 + scale * (scale * start.cwiseAbs().maxCoeff() + v.cwiseAbs().maxCoeff()));
  const double cut = negligible(J);
  auto on_face = [&](VectorXd& qdot, const Mask& free, VectorXd& multiplier) {
    if (free.any()) {
      const Indices f = where(free);
      const VectorXd step = RangeAndNull(J(Eigen::all, f), cut).pseudo_solve(v - J * qdot);
      qdot(f) += step;
    }
    multiplier.noalias() = J.transpose() * (J * qdot - v);
    return true;
  };
  Mask at_lower(start.size()), at_upper(start.size());
  mark_held(start, lower, upper, at_lower, at_upper);
  FaceWork work(start.size());
  auto qdot = settled(start, lower, upper, at_lower, at_upper,
                      Mask::Constant(start.size(), false), on_face, size, work);
  if (!qdot) return std::nullopt;
  const VectorXd gradient = J.transpose() * (J * *qdot - v);
  return Face{*qdot, (qdot->array() <= lower.array()) && (gradient.array() > size),
              (qdot->array() >= upper.array()) && (gradient.array() < -size)};
}

}  // namespace

Prioritized::Prioritized(int nv, int m, int n_in, Exact exact)
    : Method(nv, m, n_in), energy_(nv, m, n_in), closest_(nv, 0, n_in, false),
      second_(nv, m, n_in), exact_(std::move(exact)), H_(nv, nv), g_(nv) {
  // stage 2 on a proxsuite problem of its own (after the infeasible first try the updated one
  // started far off), without the duality-gap test and with up to 1000 iterations: its
  // solutions lie on a face of the box, w on the boundary of what the box can give, where the
  // gap test does not settle (docs/benchmarks.md)
  second_.qp.set_duality_gap_check(false);
  second_.qp.set_max_iter(1000);
}

std::unique_ptr<Method> Prioritized::fresh() const {
  return std::make_unique<Prioritized>(nv, m, n_in, exact_);
}

const StepResult& Prioritized::solve(const Problem& p) {
  for (ProxQP* qp : {&energy_.qp, &closest_, &second_.qp}) {
    qp->solver_time = 0.0;
    qp->iterations = 0;
  }
  const Rows* rows = p.rows();
  auto qdot = energy_.solve(p.W, p.c, p.J, p.v, p.lower, p.upper, rows);
  Status status = SOLVED;
  if (!qdot && finite(p.W) && finite(p.c)) {  // a NaN objective has no least energy
    auto found = closest_velocity(p, rows);
    if (found) {
      std::optional<Face> face;
      if (!rows) face = closest_on_face(p.J, p.v, p.lower, p.upper, *found);
      if (face) found = face->qdot;
      const VectorXd w = p.J * *found;
      const bool met = (w - p.v).norm() <= kResidualTol;
      auto least = second_.solve(p.W, p.c, p.J, w, p.lower, p.upper, rows, true);
      const auto start = std::chrono::steady_clock::now();
      if (!least)
        least = exact_.active_set_qp(p.W, p.c, p.lower, p.upper, *found, &p.J, &w, rows);
      if (face) {
        auto exact = least_energy_on_face(p.W, p.c, p.J, w, p.lower, p.upper,
                                          least ? *least : *found, face->forced_lower,
                                          face->forced_upper);
        if (exact) least = std::move(exact);
      }
      second_.qp.solver_time += seconds_since(start);
      qdot = least ? std::move(least) : std::move(found);
      status = met ? SOLVED : LIMITED;
    }
  }
  result.solver_time = energy_.qp.solver_time + closest_.solver_time + second_.qp.solver_time;
  result.iterations = energy_.qp.iterations + closest_.iterations + second_.qp.iterations;
  if (!qdot) return failed();
  result.qdot = *qdot;
  result.status = status;
  result.alpha = 1.0;
  return result;
}

// stage 1: a qd of the limits nearest to J qd = v, inside the box
std::optional<VectorXd> Prioritized::closest_velocity(const Problem& p, const Rows* rows) {
  if (!finite(p.J) || !finite(p.v) || (p.lower.array() > p.upper.array()).any())
    return std::nullopt;
  H_.noalias() = p.J.transpose() * p.J;
  g_.noalias() = -p.J.transpose() * p.v;
  if (closest_.solve(H_, g_, nullptr, nullptr, p.lower, p.upper, rows))
    return closest_.x().cwiseMax(p.lower).cwiseMin(p.upper);
  const auto start = std::chrono::steady_clock::now();
  std::optional<VectorXd> found =
      rows ? exact_.active_set_qp(H_, g_, p.lower, p.upper, closest_.x(), nullptr, nullptr, rows)
           : exact_.closest_in_box(p.J, p.v, p.lower, p.upper);
  closest_.solver_time += seconds_since(start);
  if (!found || !std::isfinite(found->squaredNorm())) return std::nullopt;
  return found->cwiseMax(p.lower).cwiseMin(p.upper);
}

const Bound python_face([](nb::module_& m) {
  nb::class_<Prioritized, Method>(m, "Prioritized", "the task as closely as the box allows, "
                                                    "then the least energy")
      .def("__init__",
           [](Prioritized* method, int nv, int m_, int n_in) {
             new (method) Prioritized(nv, m_, n_in, exact_routes());
           },
           nb::arg("nv"), nb::arg("m"), nb::arg("n_in") = 0);
});

}  // namespace
}  // namespace prrr
