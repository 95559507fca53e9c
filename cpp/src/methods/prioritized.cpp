// prrr_pin.methods.prioritized: the task as closely as the box allows, then the least energy.
#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "../proxqp.hpp"

namespace prrr {

namespace {

constexpr double kResidualTol = 1e-9;  // prrr_pin.methods.prioritized.RESIDUAL_TOL
constexpr double kFaceTol = 1e-9;      // prrr_pin.methods.prioritized.FACE_TOL
using Indices = Eigen::Array<Eigen::Index, Eigen::Dynamic, 1>;

Indices where(const Mask& mask) {
  Indices out(mask.count());
  for (Eigen::Index i = 0, k = 0; i < mask.size(); ++i)
    if (mask(i)) out(k++) = i;
  return out;
}

// prrr_pin.methods.prioritized.negligible: a singular value of some of J's columns below this
// counts as zero
double negligible(const MatrixXd& J) {
  return static_cast<double>(std::max(J.rows(), J.cols())) *
         std::numeric_limits<double>::epsilon() * J.cwiseAbs().maxCoeff();
}

// prrr_pin.methods.prioritized.range_and_null: A = U diag(s) V^T cut to the singular values
// above ``cut``, N a basis of A's null space
struct RangeAndNull {
  RangeAndNull(const MatrixXd& A, double cut) {
    Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const VectorXd& all = svd.singularValues();
    const Eigen::Index rank = (all.array() > cut).count();
    U = svd.matrixU().leftCols(rank);
    s = all.head(rank);
    V = svd.matrixV().leftCols(rank);
    N = svd.matrixV().rightCols(A.cols() - rank);
  }
  VectorXd pseudo_solve(const VectorXd& r) const {  // A^+ r
    return V * (U.transpose() * r).cwiseQuotient(s);
  }
  MatrixXd U, V, N;
  VectorXd s;
};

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

// prrr_pin.methods.prioritized.least_energy_on_face: stage 2 exact on a face
std::optional<VectorXd> least_energy_on_face(const MatrixXd& W, const VectorXd& c,
                                             const MatrixXd& J, const VectorXd& w,
                                             const VectorXd& lower, const VectorXd& upper,
                                             const VectorXd& start, const Face& face) {
  const double reach = start.cwiseAbs().maxCoeff();
  const double size = kFaceTol * (1.0 + W.cwiseAbs().maxCoeff() * reach + c.cwiseAbs().maxCoeff());
  const double met = kFaceTol * (1.0 + J.cwiseAbs().maxCoeff() * reach + w.cwiseAbs().maxCoeff());
  const double cut = negligible(J);
  auto on_face = [&](VectorXd& qdot, const Mask& free, VectorXd& multiplier) {
    std::optional<RangeAndNull> parts;
    Indices f;
    if (free.any()) {
      f = where(free);
      const Indices h = where(!free);
      parts.emplace(J(Eigen::all, f), cut);
      const VectorXd particular = parts->pseudo_solve(w - J(Eigen::all, h) * qdot(h));
      qdot(f) = particular;
      const MatrixXd& N = parts->N;
      if (N.cols() > 0) {
        const VectorXd gradient = W * qdot + c;
        const MatrixXd reduced = N.transpose() * W(f, f) * N;
        const VectorXd z = reduced.llt().solve(-(N.transpose() * gradient(f)));
        qdot(f) += N * z;
      }
    }
    if ((J * qdot - w).cwiseAbs().maxCoeff() > met) return false;
    multiplier.noalias() = W * qdot + c;
    if (parts) {
      const VectorXd lam = -(parts->U * (parts->V.transpose() * multiplier(f))
                                            .cwiseQuotient(parts->s));
      multiplier.noalias() += J.transpose() * lam;
    }
    return true;
  };
  Mask at_lower(start.size()), at_upper(start.size());
  mark_held(start, lower, upper, at_lower, at_upper);
  at_lower = at_lower || face.forced_lower;
  at_upper = (at_upper || face.forced_upper) && !at_lower;
  FaceWork work(start.size());
  return settled(start, lower, upper, at_lower, at_upper, face.forced_lower || face.forced_upper,
                 on_face, size, work);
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
                                            least ? *least : *found, *face);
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
