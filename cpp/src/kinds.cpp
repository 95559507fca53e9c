// What the parts of each kind share: a task's gain and weight and a table task's reference,
// the objective's sum of its terms' parts and of their values, a method's FAILED answer.
#include "core.hpp"

namespace prrr {

Task::Task(int n, VectorXd k, double w) : n_rows(n), gain(std::move(k)), weight(w) {}

void TableTask::set_reference(RowMatrix first, RowMatrix second) {
  first_ = std::move(first);
  second_ = std::move(second);
}

Objective::Objective(std::vector<std::unique_ptr<Term>> terms) : terms_(std::move(terms)) {}

void Objective::fill(State& state, MatrixXd& W, VectorXd& c) {
  // the first part of each written, the others added, in the terms' order
  bool first_quadratic = true, first_linear = true;
  for (auto& term : terms_) {
    double s;
    const MatrixXd* A;
    if (term->quadratic(state, s, A)) {
      if (first_quadratic) W.noalias() = *A * s; else W.noalias() += *A * s;
      first_quadratic = false;
    }
    const VectorXd* b;
    if (term->linear(state, s, b)) {
      if (first_linear) c.noalias() = *b * s; else c.noalias() += *b * s;
      first_linear = false;
    }
  }
  if (first_linear) c.setZero();
}

double Objective::value(State& state, const VectorXd& qdot) {
  double total = 0.0;
  for (auto& term : terms_) total += term->value(state, qdot);
  return total;
}

void objective_along(std::shared_ptr<const pinocchio::Model> model,
                     const std::vector<const Term*>& terms, const Eigen::Ref<const RowMatrix>& q,
                     const Eigen::Ref<const RowMatrix>& qdot,
                     const Eigen::Ref<const VectorXd>& qdot_previous, double dt,
                     Eigen::Ref<VectorXd> out) {
  std::vector<std::unique_ptr<Term>> copies;  // its own: a term keeps what a step computed
  for (const Term* term : terms) copies.push_back(term->copy());
  Objective objective(std::move(copies));
  State state(std::move(model));
  VectorXd previous = qdot_previous, now;
  for (Eigen::Index k = 0; k < qdot.rows(); ++k) {
    state.update(q.row(k).transpose());
    state.set_step(previous, dt);
    now = qdot.row(k).transpose();
    out[k] = objective.value(state, now);
    previous = now;
  }
}

const StepResult& Method::failed() {
  result.qdot.setZero();
  result.status = FAILED;
  result.alpha = 1.0;
  return result;
}

}  // namespace prrr
