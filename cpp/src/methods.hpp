// The methods (methods/*.cpp), bound under their Python names (prrr_pin.Analytic, ...): each
// solves a step's Problem (core.hpp) and returns its StepResult. Notation of ERRATA.md: W and c
// come from the objective terms, J and v from the tasks, the box and the rows from the limits.
// Each method's fresh() is a method of the same options that has solved nothing: a pipeline's
// own.
#pragma once

#include "proxqp.hpp"

namespace prrr {

// the paper's closed form (eq. 8-10, ERRATA), damped near a singular configuration; it knows
// no limits
class Analytic : public Method {
 public:
  Analytic(int nv, int m, double singular_tol = 1e-4, int n_in = 0);
  const StepResult& solve(const Problem& p) override;
  std::unique_ptr<Method> fresh() const;
  const double singular_tol;

 private:
  ClosedForm closed_form_;
};

// the tasks as weighted least-squares terms (eq. 33-38, ERRATA),
//   min 1/2 qd^T (W + J^T diag(w) J) qd + (c - J^T diag(w) v)^T qd  s.t.  box (and rows)
class DriftQP : public Method {
 public:
  DriftQP(int nv, int m, int n_in, Exact exact);
  const StepResult& solve(const Problem& p) override;
  std::unique_ptr<Method> fresh() const;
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
  std::unique_ptr<Method> fresh() const;
  bool inside_box() const { return qp_.qp.inside_box; }  // as DriftQP's
  const bool smooth;

 private:
  std::optional<std::pair<VectorXd, double>> exact_scaling(const Problem& p, const Rows* rows);
  EqualityQP qp_;
  LargestScale scaling_;
  Exact exact_;
  // whether the scaling QP stopped short since the last step solved as posed
  bool scaling_stalls_ = false;
};

// the task as closely as the box allows (stage 1), then the least energy there (stage 2)
class Prioritized : public Method {
 public:
  Prioritized(int nv, int m, int n_in, Exact exact);
  const StepResult& solve(const Problem& p) override;
  std::unique_ptr<Method> fresh() const;

 private:
  std::optional<VectorXd> closest_velocity(const Problem& p, const Rows* rows);
  EqualityQP energy_;
  ProxQP closest_;
  EqualityQP second_;
  Exact exact_;
  MatrixXd H_;
  VectorXd g_;
};

}  // namespace prrr
