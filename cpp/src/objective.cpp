// prrr_pin.objective: W = sum_i s_i A_i(q), c = sum_i r_i b_i(q), and its terms.
#include <pinocchio/algorithm/joint-configuration.hpp>

#include "core.hpp"

namespace prrr {

namespace {

// prrr_pin.objective.kinetic: wk D(q) (mass metric) or wk I
class Kinetic : public Term {
 public:
  Kinetic(double wk, bool mass, int nv) : wk_(wk), mass_(mass), identity_(MatrixXd::Identity(nv, nv)) {}
  bool quadratic(State& state, double& s, const MatrixXd*& A) override {
    s = wk_;
    A = mass_ ? &state.D : &identity_;
    return true;
  }

 private:
  const double wk_;
  const bool mass_;
  const MatrixXd identity_;
};

// prrr_pin.objective.potential: c part wp g(q)
class Potential : public Term {
 public:
  explicit Potential(double wp) : wp_(wp) {}
  bool linear(State& state, double& r, const VectorXd*& b) override {
    r = wp_;
    b = &state.g;
    return true;
  }

 private:
  const double wp_;
};

// prrr_pin.objective.posture: W part weight I, c part -weight gain (q_ref (-) q)
class Posture : public Term {
 public:
  Posture(const VectorXd& q_ref, double weight, double gain)
      : q_ref_(q_ref), weight_(weight), gain_(gain) {}
  bool quadratic(State& state, double& s, const MatrixXd*& A) override {
    if (identity_.rows() != state.model.nv) identity_ = MatrixXd::Identity(state.model.nv, state.model.nv);
    s = weight_;
    A = &identity_;
    return true;
  }
  bool linear(State& state, double& r, const VectorXd*& b) override {
    back_ = pinocchio::difference(state.model, state.q, q_ref_);
    r = -weight_ * gain_;
    b = &back_;
    return true;
  }

 private:
  const VectorXd q_ref_;
  const double weight_, gain_;
  MatrixXd identity_;
  VectorXd back_;
};

}  // namespace

std::unique_ptr<Term> kinetic(double wk, bool mass_metric, int nv) {
  return std::make_unique<Kinetic>(wk, mass_metric, nv);
}
std::unique_ptr<Term> potential(double wp) { return std::make_unique<Potential>(wp); }
std::unique_ptr<Term> posture(const VectorXd& q_ref, double weight, double gain) {
  return std::make_unique<Posture>(q_ref, weight, gain);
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
