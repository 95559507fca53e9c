// The objective W = sum_i s_i A_i(q), c = sum_i r_i b_i(q), and its built-in terms.
#include <pinocchio/algorithm/joint-configuration.hpp>

#include "core.hpp"

namespace prrr {

namespace {
// I (nv, nv), made at the first state a term sees and kept in ``kept``
const MatrixXd& identity(MatrixXd& kept, int nv) {
  if (kept.rows() != nv) kept = MatrixXd::Identity(nv, nv);
  return kept;
}
}  // namespace

// W part wk D(q) or wk I
Kinetic::Kinetic(double wk_, bool mass) : wk(wk_), mass_metric(mass) {}

bool Kinetic::quadratic(State& state, double& s, const MatrixXd*& A) {
  s = wk;
  A = mass_metric ? &state.D : &identity(identity_, state.model.nv);
  return true;
}

bool Potential::linear(State& state, double& r, const VectorXd*& b) {
  r = wp;
  b = &state.g;
  return true;
}

Posture::Posture(VectorXd q, double w, double k) : q_ref(std::move(q)), weight(w), gain(k) {}

bool Posture::quadratic(State& state, double& s, const MatrixXd*& A) {
  s = weight;
  A = &identity(identity_, state.model.nv);
  return true;
}

bool Posture::linear(State& state, double& r, const VectorXd*& b) {
  back_ = pinocchio::difference(state.model, state.q, q_ref);  // q_ref (-) q
  r = -weight * gain;
  b = &back_;
  return true;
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

}  // namespace prrr
