// What the QP methods share: proxsuite's dense solver built once, updated and warm-started each
// step, the shortcut that skips it where no bound is active, and the exact solves on a face of
// the box. proxsuite itself is included by proxqp.cpp alone.
#pragma once

#include <algorithm>
#include <chrono>
#include <optional>

#include <Eigen/Cholesky>

#include "core.hpp"

namespace prrr {

using Mask = Eigen::Array<bool, Eigen::Dynamic, 1>;
using Indices = Eigen::Array<Eigen::Index, Eigen::Dynamic, 1>;

// the bounds x lies on, to kMargin (a point box counts as its lower bound)
void mark_held(const VectorXd& x, const VectorXd& lower, const VectorXd& upper, Mask& at_lower,
               Mask& at_upper);

// whether x lies in the box, at least ``margin`` from either side (NaN never does)
bool within(const VectorXd& x, const VectorXd& lower, const VectorXd& upper, double margin = 0.0);
bool finite(const MatrixXd& a);
bool finite(const VectorXd& a);
double seconds_since(std::chrono::steady_clock::time_point start);

// A = L L^T of a symmetric positive definite A, L kept: Eigen's column-by-column LLT, which its
// blocked LLT calls below 32 rows and which is faster above, at the sizes of a step
// (docs/benchmarks.md); no condition estimate
class Cholesky {
 public:
  explicit Cholesky(Eigen::Index n = 0) : L_(n, n) {}
  bool compute(const MatrixXd& A);  // false where A is not positive definite
  auto L() const { return L_.triangularView<Eigen::Lower>(); }
  auto U() const { return L_.transpose().triangularView<Eigen::Upper>(); }  // L^T
  // the least of L's diagonal entries squared against A's own diagonal: each row's share
  // independent of the rows before it (in A's metric), 0 for a dependent one
  double least_pivot_share(const MatrixXd& A) const;
  template <class Rhs>
  void solve_in_place(Rhs& x) const {  // x = A^-1 x
    L().solveInPlace(x);
    U().solveInPlace(x);
  }
 private:
  MatrixXd L_;
};

// Built once (init on the first step), then update and solve. A solve warm-starts from the
// previous result when that one was solved, and starts from proxsuite's equality-constrained
// guess otherwise: warm-starting from no result or from an infeasible one made proxsuite report
// feasible problems infeasible or run to its iteration limit (measured). proxsuite reads only
// the lower triangle of H: every H given is full and symmetric. After a step whose answer
// touched no bound (by more than kMargin), the next first tries the optimum without the box
// (a Cholesky solve) and calls proxsuite only where that leaves the box; after a step with an
// active bound it goes straight to proxsuite, warm. skips_when_slack = false keeps a QP out of
// this (the scaling QP, which only runs where the box binds). A problem with a NaN or an
// infinity is not solved: proxsuite would run to its iteration limit on it.
class ProxQP {
 public:
  // guesses_active_set (a QP in the box alone): after a solved step, the next one first tries
  // that answer's active bounds (box_qp_on_face)
  ProxQP(int n, int n_eq, int n_in, bool skips_when_slack = true,
         bool guesses_active_set = false);
  ~ProxQP();
  // one update and solve (A, b: none without equality rows); true when solved
  bool solve(const MatrixXd& H, const VectorXd& g, const MatrixXd* A, const VectorXd* b,
             const VectorXd& lower, const VectorXd& upper, const Rows* rows);
  // true, and proxsuite is skipped this step, where the optimum without the box was found and
  // lies in the box and meets the rows
  bool bypassed(bool found, const VectorXd& x, const VectorXd& lower, const VectorXd& upper,
                const Rows* rows);
  const VectorXd& x() const;  // the last solution (proxsuite's, or the guessed one)
  double default_primal_infeasibility() const { return default_primal_inf_; }
  void set_primal_infeasibility(double eps);
  void set_duality_gap_check(bool on);
  void set_max_iter(int n);

  bool try_unbounded = true, inside_box = false;
  // the bounds the next step's guess holds active (guesses_active_set)
  Mask at_lower, at_upper;
  int iterations = 0;
  double solver_time = 0.0;

 private:
  // the answer on the last answer's active rows and bounds held as equalities, where it meets
  // every row and bound and its multipliers have their signs (then it is the optimum)
  bool on_last_active_set(const MatrixXd& H, const VectorXd& g, const MatrixXd* A,
                          const VectorXd* b, const VectorXd& lower, const VectorXd& upper,
                          const Rows& rows);
  void mark_active(const VectorXd& x, const VectorXd& lower, const VectorXd& upper,
                   const Rows* rows);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const bool skips_when_slack_, guesses_;
  bool warm_ = false;  // the next solve warm-starts (on the same rows)
  double default_primal_inf_;
  // the last answer's active rows and bounds (at l or u, at lower or upper), where it had rows
  Mask row_low_, row_up_, box_low_, box_up_;
  bool active_known_ = false, guessed_ = false;
  VectorXd guess_;  // the guessed answer
  VectorXd Cx_;     // C x of the last answer (or guess) checked
  // the last active set's solve: the held bounds' unknowns fixed, the equality rows (A's and
  // the held rows) through a Schur complement on a Cholesky of H over the free unknowns
  MatrixXd H_free_, E_, E_free_, S_;
  Indices held_rows_, held_box_, free_;
  VectorXd e_, x_held_, r_free_, z_, lambda_, x_free_, nu_;
  Cholesky llt_, schur_;
};

// the buffers of settled, sized once: a step on the guess's path allocates nothing in it
struct FaceWork {
  explicit FaceWork(Eigen::Index n)
      : free(n), held_off(n), gap(n), x(n), multiplier(n), outside(n), wrong(n) {}
  Mask free, held_off;
  VectorXd gap, x, multiplier, outside, wrong;
};

// a box QP's answer found exactly by guessing its face: at_lower and at_upper held (updated in
// place to the answer's); on_face(qdot, free, multiplier) solves the face (the held joints at
// their bounds) in place and gives every bound's multiplier (>= 0 on a lower bound held, <= 0
// on an upper), false where the face has none. Then a free joint out of the box is held at the
// bound it crossed (the worst first), else a held bound whose multiplier has the wrong sign by
// more than ``size`` is freed (the worst first), and where the face has no answer the held
// joint that started farthest from its bound is freed; never a ``kept`` one, nor a joint whose
// box is a point. Up to 2 n + 1 faces; nothing where it does not settle
template <class OnFace>
std::optional<VectorXd> settled(VectorXd qdot, const VectorXd& lower, const VectorXd& upper,
                                Mask& at_lower, Mask& at_upper, const Mask& kept,
                                const OnFace& on_face, double size, FaceWork& w) {
  const Eigen::Index n = qdot.size();
  w.held_off = kept || (upper.array() <= lower.array());  // never freed
  w.gap = (qdot - lower).cwiseMin(upper - qdot);  // how far each joint started from its bounds
  for (Eigen::Index round = 0; round < 2 * n + 1; ++round) {
    w.free = !(at_lower || at_upper);
    w.x = at_lower.select(lower, at_upper.select(upper, qdot));
    Eigen::Index k = 0;
    if (!on_face(w.x, w.free, w.multiplier)) {
      w.outside = (w.free || w.held_off).select(-kInf, w.gap);  // the held ones that may go
      if (w.outside.maxCoeff(&k) == -kInf) return std::nullopt;
      at_lower(k) = at_upper(k) = false;
      continue;
    }
    qdot = w.x;
    w.outside = w.free.select((lower - qdot).cwiseMax(qdot - upper), 0.0);
    if (w.outside.maxCoeff(&k) > 0.0) {
      (qdot(k) < lower(k) ? at_lower : at_upper)(k) = true;
      continue;
    }
    w.wrong = at_lower.select(-w.multiplier, at_upper.select(w.multiplier, 0.0));
    w.wrong = w.held_off.select(0.0, w.wrong);
    if (w.wrong.maxCoeff(&k) <= size) return qdot;
    at_lower(k) = at_upper(k) = false;
  }
  return std::nullopt;
}

// min 1/2 x^T H x + g^T x in the box (H > 0) from a guess of its active bounds (settled;
// at_lower and at_upper updated in place), each face one Cholesky solve of H with the held rows
// and columns those of the identity, the held bounds' multipliers the gradient H x + g; with
// none held, x = -H^-1 g. Nothing where the guess does not settle (then a solver decides)
class FaceGuess {
 public:
  explicit FaceGuess(int n) : A_(n, n), b_(n), llt_(n), work_(n) {}
  std::optional<VectorXd> solve(const MatrixXd& H, const VectorXd& g, const VectorXd& lower,
                                const VectorXd& upper, Mask& at_lower, Mask& at_upper);
 private:
  MatrixXd A_;
  VectorXd b_;
  Cholesky llt_;
  FaceWork work_;
};

Indices where(const Mask& mask);  // the indices where mask holds
// the same into out, resized only where their count changes (a mask expression unevaluated)
template <class Derived>
void where(const Eigen::ArrayBase<Derived>& mask, Indices& out) {
  out.resize(mask.count());
  for (Eigen::Index i = 0, k = 0; i < mask.size(); ++i)
    if (mask(i)) out(k++) = i;
}

// a singular value of some of J's columns below this counts as zero: max(J.shape) eps times
// J's largest entry in size, numpy's rank test on the scale of the whole J (a joint that does
// not move the task, its column 1e-16 from roundoff, has no rank on its own)
double negligible(const MatrixXd& J);

// A = U diag(s) V^T cut to the singular values
// above ``cut``, N a basis of A's null space
struct RangeAndNull {
  RangeAndNull(const MatrixXd& A, double cut);
  VectorXd pseudo_solve(const VectorXd& r) const;  // A^+ r
  MatrixXd U, V, N;
  VectorXd s;
};

// min 1/2 x^T W x + c^T x s.t. J x = w in the box, exact on a face (settled, from the bounds
// start lies on and the forced ones held throughout): the free joints F from J_F x_F = w -
// J_h x_h, whose rank may be below J's (prioritized's stage 2), as x_F = J_F^+ r + N z, N a basis
// of J_F's null space and z the least energy along it; the held bounds' multipliers
// W x + c + J^T lam, lam the least-norm multipliers of J x = w. Nothing where J x = w has no
// solution on a face tried, the energy along it has no unique least, or it does not settle
std::optional<VectorXd> least_energy_on_face(const MatrixXd& W, const VectorXd& c,
                                             const MatrixXd& J, const VectorXd& w,
                                             const VectorXd& lower, const VectorXd& upper,
                                             const VectorXd& start, const Mask& forced_lower,
                                             const Mask& forced_upper);

// the closed form of Analytic (methods/analytic.cpp), undamped where asked through singular_tol
struct ClosedForm {
  ClosedForm(int nv, int m, double singular_tol = 1e-4);
  // qd (nothing where W is not positive definite or a term not finite), its status
  // (SOLVED or DAMPED); the seconds in the factorisations added to ``spent``
  std::optional<VectorXd> solve(const MatrixXd& W, const VectorXd& c, const MatrixXd& J,
                                const VectorXd& v, Status& status, double& spent);
  const double singular_tol;
 private:
  MatrixXd rhs_, A_;
};

// min 1/2 qd^T W qd + c^T qd s.t. J qd = v in the box on proxsuite, the closed form (undamped)
// as the answer wherever it lies inside the box
class EqualityQP {
 public:
  EqualityQP(int nv, int m, int n_in) : qp(nv, m, n_in), unbounded_(nv, m) {}
  std::optional<VectorXd> solve(const MatrixXd& W, const VectorXd& c, const MatrixXd& J,
                                const VectorXd& v, const VectorXd& lower,
                                const VectorXd& upper, const Rows* rows, bool feasible = false);
  ProxQP qp;
 private:
  ClosedForm unbounded_;
};

}  // namespace prrr
