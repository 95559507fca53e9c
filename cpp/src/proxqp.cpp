#include "proxqp.hpp"

#include <cmath>
#include <map>

#include <Eigen/SVD>
#include <proxsuite/proxqp/dense/dense.hpp>

namespace prrr {

namespace pq = proxsuite::proxqp;
using clock_type = std::chrono::steady_clock;

bool within(const VectorXd& x, const VectorXd& lower, const VectorXd& upper, double margin) {
  if (x.size() == 0) return true;
  // NaN compares false: a NaN entry never lies inside
  return ((x - lower).array() >= margin).all() && ((upper - x).array() >= margin).all();
}

void mark_held(const VectorXd& x, const VectorXd& lower, const VectorXd& upper, Mask& at_lower,
               Mask& at_upper) {
  at_lower = x.array() <= (lower.array() + kMargin);
  at_upper = (x.array() >= (upper.array() - kMargin)) && !at_lower;
}

bool finite(const MatrixXd& a) { return std::isfinite(a.squaredNorm()); }
bool finite(const VectorXd& a) { return std::isfinite(a.squaredNorm()); }

double seconds_since(clock_type::time_point start) {
  return std::chrono::duration<double>(clock_type::now() - start).count();
}

// proxsuite's dense problems, one for each number of bounded rows met: a row limit's row
// without a bound (a far pair of the collision limit) stays out of proxsuite, whose cost grows
// with its rows. The problem of one count is built on its first step and updated after.
struct ProxQP::Impl {
  Impl(int n_, int n_eq_, int n_in) : n(n_), n_eq(n_eq_), C(n_in, n_), l(n_in), u(n_in) {}
  // the problem of n_rows bounded rows, made with prrr_pin's settings on its first step (its
  // dense backend proxsuite's choice for its size)
  pq::dense::QP<double>& of(int n_rows) {
    auto& qp = problems[n_rows];
    if (!qp) {
      qp = std::make_unique<pq::dense::QP<double>>(n, n_eq, n_rows, true);
      auto& s = qp->settings;
#define PRRR_SET(setting, value) s.setting = value;
      PRRR_QP_SETTINGS(PRRR_SET)
#undef PRRR_SET
    }
    return *qp;
  }
  const int n, n_eq;
  // the settings a method changes, kept for every problem
  double eps_primal_inf = 0.0;
  bool check_duality_gap = true;
  int max_iter = 0;
  std::map<int, std::unique_ptr<pq::dense::QP<double>>> problems;
  std::map<int, bool> ready;
  pq::dense::QP<double>* last = nullptr;  // the problem of the last solve
  MatrixXd C;  // the bounded rows, first
  VectorXd l, u;
};

ProxQP::ProxQP(int n, int n_eq, int n_in, bool skips_when_slack, bool guesses_active_set)
    : at_lower(Mask::Constant(n, false)),
      at_upper(Mask::Constant(n, false)),
      impl_(std::make_unique<Impl>(n, n_eq, n_in)), skips_when_slack_(skips_when_slack),
      guesses_(guesses_active_set) {
  auto& im = *impl_;
  im.last = &im.of(n_in);
  const auto& s = im.last->settings;
  default_primal_inf_ = im.eps_primal_inf = s.eps_primal_inf;
  im.check_duality_gap = s.check_duality_gap;
  im.max_iter = static_cast<int>(s.max_iter);
}

ProxQP::~ProxQP() = default;

const VectorXd& ProxQP::x() const { return guessed_ ? guess_ : impl_->last->results.x; }
void ProxQP::set_primal_infeasibility(double eps) { impl_->eps_primal_inf = eps; }
void ProxQP::set_duality_gap_check(bool on) { impl_->check_duality_gap = on; }
void ProxQP::set_max_iter(int n) { impl_->max_iter = n; }

bool ProxQP::solve(const MatrixXd& H, const VectorXd& g, const MatrixXd* A, const VectorXd* b,
                   const VectorXd& lower, const VectorXd& upper, const Rows* rows) {
  inside_box = false;
  // a NaN or an infinity would run proxsuite to its iteration limit
  if (!finite(H) || !finite(g) || (A && (!finite(*A) || !finite(*b))) ||
      (rows && !finite(rows->C))) {
    try_unbounded = false;
    return false;
  }
  guessed_ = false;
  if (rows && active_known_) {  // a step like the last: its active set, solved exactly
    const auto start = clock_type::now();
    guessed_ = on_last_active_set(H, g, A, b, lower, upper, *rows);
    solver_time += seconds_since(start);
    if (guessed_) {
      warm_ = false;  // proxsuite's last result is older than this answer
      at_lower.setConstant(false);
      at_upper.setConstant(false);
      try_unbounded = skips_when_slack_ && within(guess_, lower, upper, kMargin) &&
                      within(Cx_, rows->l, rows->u, kMargin);  // Cx_: C guess_
      mark_active(guess_, lower, upper, rows);
      return true;
    }
  }
  auto& im = *impl_;
  int n_rows = 0;  // the rows with a bound, in order
  if (rows) {
    for (Eigen::Index r = 0; r < rows->C.rows(); ++r) {
      if (rows->l[r] == -kInf && rows->u[r] == kInf) continue;
      im.C.row(n_rows) = rows->C.row(r);
      im.l[n_rows] = rows->l[r];
      im.u[n_rows] = rows->u[r];
      ++n_rows;
    }
  }
  auto& qp = im.of(n_rows);
  // a warm start from the previous answer where it was solved on the same rows
  const bool warm = warm_ && &qp == im.last;
  auto& settings = qp.settings;
  settings.eps_primal_inf = im.eps_primal_inf;
  settings.check_duality_gap = im.check_duality_gap;
  settings.max_iter = im.max_iter;
  settings.initial_guess = warm ? pq::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT
                                : pq::InitialGuessStatus::EQUALITY_CONSTRAINED_INITIAL_GUESS;
  using Mat = std::optional<Eigen::Ref<const MatrixXd>>;
  using Vec = std::optional<Eigen::Ref<const VectorXd>>;
  const auto top = [&](const auto& a) { return a.topRows(n_rows); };
  const Mat A_ = A ? Mat(*A) : std::nullopt;
  const Vec b_ = b ? Vec(*b) : std::nullopt;
  const Mat C_ = n_rows ? Mat(top(im.C)) : std::nullopt;
  const Vec l_ = n_rows ? Vec(im.l.head(n_rows)) : std::nullopt,
            u_ = n_rows ? Vec(im.u.head(n_rows)) : std::nullopt;
  const auto start = clock_type::now();
  if (im.ready[n_rows]) {
    qp.update(H, g, A_, b_, C_, l_, u_, lower, upper);
  } else {
    qp.init(H, g, A_, b_, C_, l_, u_, lower, upper);
    im.ready[n_rows] = true;
  }
  qp.solve();
  solver_time += seconds_since(start);
  im.last = &qp;
  const auto& x = qp.results.x;
  iterations += static_cast<int>(qp.results.info.iter);
  const bool solved = qp.results.info.status == pq::QPSolverOutput::PROXQP_SOLVED &&
                      std::isfinite(x.squaredNorm());
  warm_ = solved;
  if (guesses_ && !rows) {  // the bounds this answer lies on, for the next step's guess
    mark_held(x, lower, upper, at_lower, at_upper);
    try_unbounded = solved;
    return solved;
  }
  at_lower.setConstant(false);
  at_upper.setConstant(false);
  if (rows) Cx_.noalias() = rows->C * x;
  try_unbounded = solved && skips_when_slack_ && within(x, lower, upper, kMargin) &&
                  (!rows || within(Cx_, rows->l, rows->u, kMargin));
  active_known_ = false;
  if (solved) mark_active(x, lower, upper, rows);
  return solved;
}

void ProxQP::mark_active(const VectorXd& x, const VectorXd& lower, const VectorXd& upper,
                         const Rows* rows) {
  active_known_ = rows != nullptr;
  if (!rows) return;
  mark_held(x, lower, upper, box_low_, box_up_);
  Cx_.noalias() = rows->C * x;
  mark_held(Cx_, rows->l, rows->u, row_low_, row_up_);
}

bool ProxQP::on_last_active_set(const MatrixXd& H, const VectorXd& g, const MatrixXd* A,
                                const VectorXd* b, const VectorXd& lower, const VectorXd& upper,
                                const Rows& rows) {
  const Eigen::Index n = H.rows(), m = A ? A->rows() : 0;
  if (row_low_.size() != rows.C.rows() || box_low_.size() != n) return false;
  // the index sets and every matrix below kept from step to step: on the last step's active
  // set this allocates nothing (Eigen's indexed views copy their indices, so the gathers and
  // the products on held unknowns are loops)
  where(row_low_ || row_up_, held_rows_);
  where(box_low_ || box_up_, held_box_);
  where(!(box_low_ || box_up_), free_);
  const Indices &held_rows = held_rows_, &held_box = held_box_, &free = free_;
  const Eigen::Index me = m + held_rows.size(), nf = free.size(), nh = held_box.size();
  if (me + held_box.size() > n) return false;  // more equalities than unknowns: proxsuite
  // H x + g + E^T lambda + (the held bounds' multipliers nu on their unknowns) = 0, E x = e,
  // x_B = the held bounds: x_F = -H_FF^-1 (r_F + E_F^T lambda), r_F = g_F + H_FB x_B, and
  // S lambda = -(e - E_B x_B) - E_F H_FF^-1 r_F with S = E_F H_FF^-1 E_F^T. With H_FF = L L^T,
  // z = L^-1 r_F and V = L^-1 E_F^T: S = V^T V, S lambda = -(e - E_B x_B + V^T z) and
  // x_F = -L^-T (z + V lambda), one triangular solve of E_F^T where H_FF^-1 E_F^T takes two.
  // A dependent row shows as a pivot of S that is a vanishing share of its diagonal entry
  E_.resize(me, n);
  e_.resize(me);
  if (m) {
    E_.topRows(m) = *A;
    e_.head(m) = *b;
  }
  for (Eigen::Index j = 0; j < held_rows.size(); ++j) {
    const Eigen::Index r = held_rows(j);
    E_.row(m + j) = rows.C.row(r);
    e_(m + j) = row_low_(r) ? rows.l(r) : rows.u(r);
  }
  guess_.resize(n);
  for (Eigen::Index j = 0; j < held_box.size(); ++j) {
    const Eigen::Index i = held_box(j);
    guess_(i) = box_low_(i) ? lower(i) : upper(i);
  }
  x_held_.resize(nh);
  for (Eigen::Index j = 0; j < nh; ++j) x_held_(j) = guess_(held_box(j));
  if (!finite(e_) || !finite(x_held_)) return false;
  H_free_.resize(nf, nf);
  r_free_.resize(nf);
  E_free_.resize(me, nf);
  for (Eigen::Index b = 0; b < nf; ++b) {
    for (Eigen::Index a = 0; a < nf; ++a) H_free_(a, b) = H(free(a), free(b));
    r_free_(b) = g(free(b));
    E_free_.col(b) = E_.col(free(b));
  }
  for (Eigen::Index j = 0; j < nh; ++j) {
    for (Eigen::Index a = 0; a < nf; ++a) r_free_(a) += H(free(a), held_box(j)) * x_held_(j);
    e_ -= E_.col(held_box(j)) * x_held_(j);
  }
  if (!llt_.compute(H_free_)) return false;
  z_ = r_free_;
  llt_.L().solveInPlace(z_);
  x_free_ = z_;
  if (me) {
    // V^T = E_F L^-T in place of E_F, solved from the right (faster than V from the left)
    llt_.U().solveInPlace<Eigen::OnTheRight>(E_free_);
    const MatrixXd& Vt = E_free_;
    S_.setZero(me, me);  // its lower triangle, all the Cholesky reads
    S_.selfadjointView<Eigen::Lower>().rankUpdate(Vt);
    // rows that are (nearly) dependent: proxsuite decides
    if (!schur_.compute(S_) || !(schur_.least_pivot_share(S_) > 1e-12)) return false;
    lambda_ = e_;
    lambda_.noalias() += Vt * z_;
    lambda_ = -lambda_;
    schur_.solve_in_place(lambda_);
    x_free_.noalias() += Vt.transpose() * lambda_;
  } else {
    lambda_.resize(0);
  }
  llt_.U().solveInPlace(x_free_);
  guess_(free) = -x_free_;
  // the held bounds' multipliers: nu = -(H x + g + E^T lambda) on their unknowns
  nu_.resize(nh);
  for (Eigen::Index j = 0; j < nh; ++j) {
    const Eigen::Index i = held_box(j);
    nu_(j) = -(H.col(i).dot(guess_) + g(i));  // H symmetric: row i is column i
    if (me) nu_(j) -= E_.col(i).dot(lambda_);
  }
  // met to proxsuite's own tolerance, the multipliers' signs to kFaceTol of the terms' size
  const double met = 1e-9, size_of = kFaceTol * (1.0 + H.cwiseAbs().maxCoeff() *
                                                    guess_.cwiseAbs().maxCoeff() +
                                                    g.cwiseAbs().maxCoeff());
  if (!finite(guess_) || !within(guess_, lower, upper, -met)) return false;
  Cx_.noalias() = rows.C * guess_;
  if (!within(Cx_, rows.l, rows.u, -met)) return false;
  // l <= c x held at l: its multiplier (of +mu c in H x + g + ... = 0) is <= 0; at u, >= 0;
  // a row with l = u (a contact's) is an equality, its multiplier of either sign
  for (Eigen::Index j = 0; j < held_rows.size(); ++j) {
    const Eigen::Index r = held_rows(j);
    const double mu = lambda_(m + j);
    if (rows.l(r) != rows.u(r) && (row_low_(r) ? mu > size_of : mu < -size_of)) return false;
  }
  for (Eigen::Index j = 0; j < held_box.size(); ++j) {
    const double mu = nu_(j);
    if (box_low_(held_box(j)) ? mu > size_of : mu < -size_of) return false;
  }
  return true;
}

bool ProxQP::bypassed(bool found, const VectorXd& x, const VectorXd& lower,
                      const VectorXd& upper, const Rows* rows) {
  inside_box = found && within(x, lower, upper) && (!rows || within(rows->C * x, rows->l, rows->u));
  if (inside_box) warm_ = false;
  return inside_box;
}

std::optional<VectorXd> FaceGuess::solve(const MatrixXd& H, const VectorXd& g,
                                         const VectorXd& lower, const VectorXd& upper,
                                         Mask& at_lower, Mask& at_upper) {
  // -M^-1 rhs into x by Cholesky; false where M is not positive definite
  auto negated_solve = [&](const MatrixXd& M, const VectorXd& rhs, VectorXd& x) {
    if (!llt_.compute(M)) return false;
    x = rhs;
    llt_.solve_in_place(x);
    x = -x;
    return true;
  };
  // a NaN where the factorisation does not read (H's upper triangle) would pass it unseen
  if (!finite(H) || !finite(g)) return std::nullopt;
  const Eigen::Index n = g.size();
  if (!(at_lower.any() || at_upper.any())) {  // the common step: the box changes nothing
    if (negated_solve(H, g, work_.x) && within(work_.x, lower, upper)) return work_.x;
  }
  auto on_face = [&](VectorXd& x, const Mask& free, VectorXd& multiplier) {
    if (free.all()) {
      if (!negated_solve(H, g, x)) return false;
    } else {
      x = free.select(0.0, x);
      A_ = H;
      b_.noalias() = H * x;
      b_ += g;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (free(i)) continue;
        A_.row(i).setZero();
        A_.col(i).setZero();
        A_(i, i) = 1.0;
        b_(i) = -x(i);
      }
      if (!negated_solve(A_, b_, x)) return false;
    }
    multiplier.noalias() = H * x;
    multiplier += g;
    return true;
  };
  return settled(VectorXd::Zero(n), lower, upper, at_lower, at_upper, Mask::Constant(n, false),
                 on_face, 0.0, work_);
}

bool Cholesky::compute(const MatrixXd& A) {
  L_ = A;
  return Eigen::internal::llt_inplace<double, Eigen::Lower>::unblocked(L_) == -1;
}

double Cholesky::least_pivot_share(const MatrixXd& A) const {
  return (L_.diagonal().array().square() / A.diagonal().array()).minCoeff();
}

Indices where(const Mask& mask) {
  Indices out;
  where(mask, out);
  return out;
}

double negligible(const MatrixXd& J) {
  return static_cast<double>(std::max(J.rows(), J.cols())) *
         std::numeric_limits<double>::epsilon() * J.cwiseAbs().maxCoeff();
}

RangeAndNull::RangeAndNull(const MatrixXd& A, double cut) {
  Eigen::JacobiSVD<MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VectorXd& all = svd.singularValues();
  const Eigen::Index rank = (all.array() > cut).count();
  U = svd.matrixU().leftCols(rank);
  s = all.head(rank);
  V = svd.matrixV().leftCols(rank);
  N = svd.matrixV().rightCols(A.cols() - rank);
}

VectorXd RangeAndNull::pseudo_solve(const VectorXd& r) const {
  return V * (U.transpose() * r).cwiseQuotient(s);
}

std::optional<VectorXd> least_energy_on_face(const MatrixXd& W, const VectorXd& c,
                                             const MatrixXd& J, const VectorXd& w,
                                             const VectorXd& lower, const VectorXd& upper,
                                             const VectorXd& start, const Mask& forced_lower,
                                             const Mask& forced_upper) {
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
        const Eigen::LLT<MatrixXd> reduced(N.transpose() * W(f, f) * N);
        // not positive definite along J_F's null space: no unique least energy on this face
        if (reduced.info() != Eigen::Success) return false;
        qdot(f) += N * reduced.solve(-(N.transpose() * gradient(f)));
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
  at_lower = at_lower || forced_lower;
  at_upper = (at_upper || forced_upper) && !at_lower;
  FaceWork work(start.size());
  return settled(start, lower, upper, at_lower, at_upper, forced_lower || forced_upper, on_face,
                 size, work);
}

ClosedForm::ClosedForm(int nv, int m, double tol) : singular_tol(tol), rhs_(nv, m + 1), A_(m, m) {}

std::optional<VectorXd> ClosedForm::solve(const MatrixXd& W, const VectorXd& c, const MatrixXd& J,
                                          const VectorXd& v, Status& status, double& spent) {
  // qd = W^-1 J^T B (v + J W^-1 c) - W^-1 c,  B = (J W^-1 J^T)^-1, floored at singular_tol
  status = FAILED;
  // a NaN where the factorisations do not read (W's upper triangle) would pass them unseen
  if (!finite(W) || !finite(c) || !finite(J) || !finite(v)) return std::nullopt;
  const int m = static_cast<int>(J.rows());
  rhs_.leftCols(m) = J.transpose();
  rhs_.col(m) = c;
  auto start = clock_type::now();
  Eigen::LLT<MatrixXd> W_llt(W);
  bool ok = W_llt.info() == Eigen::Success;
  if (ok) W_llt.solveInPlace(rhs_);
  spent += seconds_since(start);
  if (!ok) return std::nullopt;  // W not positive definite: a URDF without proper inertias
  A_.noalias() = J * rhs_.leftCols(m);
  start = clock_type::now();
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(A_, Eigen::EigenvaluesOnly);
  spent += seconds_since(start);
  const auto& lambda = eig.eigenvalues();
  const double floor = std::max(singular_tol * lambda[m - 1], 1e-12);
  status = SOLVED;
  if (lambda[0] < floor) {
    A_.diagonal().array() += floor - lambda[0];
    status = DAMPED;
  }
  VectorXd b = v;
  b.noalias() += J * rhs_.col(m);
  start = clock_type::now();
  Eigen::LLT<MatrixXd> A_llt(A_);
  ok = A_llt.info() == Eigen::Success;
  if (ok) A_llt.solveInPlace(b);
  spent += seconds_since(start);
  VectorXd qdot = rhs_.leftCols(m) * b - rhs_.col(m);
  if (!ok || !std::isfinite(qdot.squaredNorm())) {  // NaN terms pass the factorisations
    status = FAILED;
    return std::nullopt;
  }
  return qdot;
}

std::optional<VectorXd> EqualityQP::solve(const MatrixXd& W, const VectorXd& c, const MatrixXd& J,
                                          const VectorXd& v, const VectorXd& lower,
                                          const VectorXd& upper, const Rows* rows, bool feasible) {
  if (qp.try_unbounded) {
    Status status;
    auto qdot = unbounded_.solve(W, c, J, v, status, qp.solver_time);
    if (qp.bypassed(qdot && status == SOLVED, qdot ? *qdot : VectorXd(), lower, upper, rows))
      return qdot;
  }
  // feasible: the caller knows a solution exists, proxsuite's infeasibility test is off
  if (feasible) qp.set_primal_infeasibility(0.0);
  const bool solved = qp.solve(W, c, &J, &v, lower, upper, rows);
  qp.set_primal_infeasibility(qp.default_primal_infeasibility());
  if (!solved) return std::nullopt;
  return qp.x();
}

}  // namespace prrr
