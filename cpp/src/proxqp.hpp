// prrr_pin.methods.proxsuite_qp.ProxsuiteQP: proxsuite's dense solver built once, updated and
// warm-started each step, and the shortcut that skips it where no bound is active. proxsuite
// itself is included by proxqp.cpp alone.
#pragma once

#include <algorithm>
#include <chrono>
#include <optional>

#include "core.hpp"

namespace prrr {

using Mask = Eigen::Array<bool, Eigen::Dynamic, 1>;

// prrr_pin.methods.proxsuite_qp.mark_held: the bounds x lies on, to kMargin (a point box
// counts as its lower bound)
void mark_held(const VectorXd& x, const VectorXd& lower, const VectorXd& upper, Mask& at_lower,
               Mask& at_upper);

// whether x lies in the box, at least ``margin`` from either side (NaN never does)
bool within(const VectorXd& x, const VectorXd& lower, const VectorXd& upper, double margin = 0.0);
bool finite(const MatrixXd& a);
bool finite(const VectorXd& a);
double seconds_since(std::chrono::steady_clock::time_point start);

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
  const VectorXd& x() const;  // the last solution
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
  void start_next(bool warm);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const bool skips_when_slack_, guesses_;
  bool ready_ = false, warm_ = false;
  double default_primal_inf_;
};

// the buffers of settled, sized once: a step on the guess's path allocates nothing in it
struct FaceWork {
  explicit FaceWork(Eigen::Index n)
      : free(n), held_off(n), gap(n), x(n), multiplier(n), outside(n), wrong(n) {}
  Mask free, held_off;
  VectorXd gap, x, multiplier, outside, wrong;
};

// prrr_pin.methods.proxsuite_qp.settled: a box QP's answer by guessing its face, at_lower and
// at_upper held (updated in place to the answer's); on_face(qdot, free, multiplier) solves the
// face (the held joints at their bounds) in place and gives every bound's multiplier, false
// where the face has no answer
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

// prrr_pin.methods.proxsuite_qp.box_qp_on_face: the box QP (H > 0) from a guess of its active
// bounds (settled; at_lower and at_upper updated in place), each face one Cholesky solve of H
// with the held rows and columns those of the identity
class FaceGuess {
 public:
  explicit FaceGuess(int n) : A_(n, n), b_(n), llt_(n), work_(n) {}
  std::optional<VectorXd> solve(const MatrixXd& H, const VectorXd& g, const VectorXd& lower,
                                const VectorXd& upper, Mask& at_lower, Mask& at_upper);
 private:
  MatrixXd A_;
  VectorXd b_;
  Eigen::LLT<MatrixXd> llt_;
  FaceWork work_;
};

using Indices = Eigen::Array<Eigen::Index, Eigen::Dynamic, 1>;
Indices where(const Mask& mask);  // the indices where mask holds

// prrr_pin.methods.proxsuite_qp.negligible: a singular value of some of J's columns below this
// counts as zero
double negligible(const MatrixXd& J);

// prrr_pin.methods.proxsuite_qp.range_and_null: A = U diag(s) V^T cut to the singular values
// above ``cut``, N a basis of A's null space
struct RangeAndNull {
  RangeAndNull(const MatrixXd& A, double cut);
  VectorXd pseudo_solve(const VectorXd& r) const;  // A^+ r
  MatrixXd U, V, N;
  VectorXd s;
};

// prrr_pin.methods.proxsuite_qp.least_energy_on_face: min 1/2 x^T W x + c^T x s.t. J x = w in
// the box, exact on a face (settled, from the bounds start lies on and the forced ones)
std::optional<VectorXd> least_energy_on_face(const MatrixXd& W, const VectorXd& c,
                                             const MatrixXd& J, const VectorXd& w,
                                             const VectorXd& lower, const VectorXd& upper,
                                             const VectorXd& start, const Mask& forced_lower,
                                             const Mask& forced_upper);

// prrr_pin.methods.analytic.Analytic.closed_form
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

// prrr_pin.methods.bounded_qp.EqualityQP: J qd = v in the box, the closed form first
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
