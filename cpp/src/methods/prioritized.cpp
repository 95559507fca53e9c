// prrr_pin.methods.prioritized: the task as closely as the box allows, then the least energy.
#include <cmath>

#include "../proxqp.hpp"

namespace prrr {

namespace {

struct Face {
  VectorXd qdot;
  Mask forced_lower, forced_upper;
};

// prrr_pin.methods.prioritized.closest_on_face: stage 1's answer exact on its face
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

class Prioritized : public Method {
 public:
  Prioritized(int nv, int m, int n_in, Exact exact)
      : Method(nv), energy_(nv, m, n_in), closest_(nv, 0, n_in, false), second_(nv, m, n_in),
        exact_(std::move(exact)), H_(nv, nv), g_(nv) {
    // stage 2 on a problem of its own, without the gap test and up to 1000 iterations
    second_.qp.set_duality_gap_check(false);
    second_.qp.set_max_iter(1000);
  }

  const StepResult& solve(const Problem& p) override {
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

 private:
  // stage 1: a qd of the limits nearest to J qd = v, inside the box
  std::optional<VectorXd> closest_velocity(const Problem& p, const Rows* rows) {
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
  EqualityQP energy_;
  ProxQP closest_;
  EqualityQP second_;
  Exact exact_;
  MatrixXd H_;
  VectorXd g_;
};

}  // namespace

std::unique_ptr<Method> prioritized(int nv, int m, int n_in, Exact exact) {
  return std::make_unique<Prioritized>(nv, m, n_in, std::move(exact));
}

}  // namespace prrr
