// Preview: the drift-corrected step over H stages of the known path ahead, S samples each, the
// joint velocities of the whole horizon z = (qd_0 .. qd_H-1) solved together and the first
// applied. Stage j is the pipeline's problem at the state the last plan predicts, q_j = q_j-1
// (+) qd_j-1 S dt, after that plan's qd_j-1, at sample k + j S (its tasks, objective terms and
// limits, the same as a step's). Its task error is linear in the earlier stages, e_j =
// e_j(plan) + J_j S dt sum_i<j (qd_i - plan_i), so the rows it asks, J_j qd_j = ff_j - K e_j,
// are
//   J_j qd_j + K J_j S dt sum_i<j qd_i = v_j + K J_j S dt sum_i<j plan_i
// and the horizon is one DriftQP problem of H nv joint velocities: W, c, box and rows block by
// block, these rows stacked. H = 1 is the drift-corrected step itself.
#include "../bindings.hpp"

namespace prrr {
namespace {

class Preview : public Method {
 public:
  Preview(int nv, int m, int n_in, int h, int s, std::unique_ptr<Method> inner)
      : Method(nv, m, n_in), horizon_(h), stride_(s), inner_(std::move(inner)),
        stacked_(h * nv, h * m, h * n_in), plan_(VectorXd::Zero(h * nv)), q_(h),
        drift_(m, nv), v_(m) {
    for (int j = 1; j < h; ++j) stages_.push_back(std::make_unique<Problem>(nv, m, n_in));
  }
  int horizon() const override { return (horizon_ - 1) * stride_ + 1; }
  void attach(StageFiller* filler) override { filler_ = filler; }
  std::unique_ptr<Method> fresh() const override {
    return std::make_unique<Preview>(nv, m, n_in, horizon_, stride_, inner_->fresh());
  }
  const StepResult& solve(const Problem& p) override;

  const int horizon_, stride_;

 private:
  const Problem& stage(int j, const Problem& first) const {
    return j == 0 ? first : *stages_[j - 1];
  }
  std::unique_ptr<Method> inner_;  // the drift QP of the whole horizon
  Problem stacked_;
  std::vector<std::unique_ptr<Problem>> stages_;  // stages 1 .. H-1
  VectorXd plan_;                                 // the last answer, shifted on by one stage
  std::vector<VectorXd> q_;                       // the states the plan predicts
  MatrixXd drift_;
  VectorXd v_;
  bool weighted_ = false;  // the stacked rows' weights set (the step's, at every stage)
  StageFiller* filler_ = nullptr;
};

const StepResult& Preview::solve(const Problem& p) {
  if (filler_ == nullptr)
    throw std::logic_error("a preview method looks ahead through its pipeline: run it in one");
  const double dt = filler_->step_dt(), span = stride_ * dt;  // a stage's [s]
  const VectorXd& K = filler_->gains();
  // the plan's states, from the step's; stage j after the plan's qd_j-1
  q_[0] = filler_->step_configuration();
  for (int j = 1; j < horizon_; ++j) {
    q_[j] = filler_->integrate(q_[j - 1], plan_.segment((j - 1) * nv, nv), span);
    filler_->fill_ahead(j * stride_, q_[j], plan_.segment((j - 1) * nv, nv), *stages_[j - 1]);
  }
  Problem& s = stacked_;
  s.W.setZero();
  s.J.setZero();
  s.C.setZero();
  if (!weighted_) {  // the rows' weights are the step's at every stage (its tasks')
    VectorXd weights(horizon_ * m);
    for (int j = 0; j < horizon_; ++j)
      weights.segment(j * m, m) = p.weight ? VectorXd::Constant(m, *p.weight) : p.weights;
    s.set_weights(weights);
    weighted_ = true;
  }
  for (int j = 0; j < horizon_; ++j) {
    const Problem& pj = stage(j, p);
    s.W.block(j * nv, j * nv, nv, nv) = pj.W;
    s.c.segment(j * nv, nv) = pj.c;
    s.lower.segment(j * nv, nv) = pj.lower;
    s.upper.segment(j * nv, nv) = pj.upper;
    s.J.block(j * m, j * nv, m, nv) = pj.J;
    v_ = pj.v;
    if (j > 0) {
      drift_.noalias() = K.asDiagonal() * pj.J * span;  // K J_j S dt, each earlier stage
      for (int i = 0; i < j; ++i) {
        s.J.block(j * m, i * nv, m, nv) = drift_;
        v_.noalias() += drift_ * plan_.segment(i * nv, nv);
      }
    }
    s.v.segment(j * m, m) = v_;
    if (n_in) {
      s.C.block(j * n_in, j * nv, n_in, nv) = pj.C;
      s.l.segment(j * n_in, n_in) = pj.l;
      s.u.segment(j * n_in, n_in) = pj.u;
    }
  }
  const StepResult& inner = inner_->solve(s);
  result.status = inner.status;
  result.alpha = inner.alpha;
  result.iterations = inner.iterations;
  result.solver_time = inner.solver_time;
  result.qdot = inner.qdot.head(nv);
  // the next step's guess: this plan one sample on (1/S of the way to each next stage), its
  // last stage held
  if (inner.status != FAILED) {
    const int n = (horizon_ - 1) * nv;
    plan_.head(n) = inner.qdot.head(n) + (inner.qdot.tail(n) - inner.qdot.head(n)) / stride_;
    plan_.tail(nv) = inner.qdot.tail(nv);
  }
  return result;
}

const Bound python_face([](nb::module_& m) {
  nb::class_<Preview, Method>(m, "Preview",
                              "the drift-corrected step over the next H samples of the path, "
                              "the first stage applied")
      .def("__init__",
           [](Preview* method, int nv, int m_, int n_in, int horizon, int stride,
              const Method& inner) {
             if (horizon < 1 || stride < 1)
               throw nb::value_error("horizon and stride: at least 1");
             if (inner.nv != horizon * nv || inner.m != horizon * m_ ||
                 inner.n_in != horizon * n_in)
               throw nb::value_error(("the horizon's method solves H nv joints: " +
                                      inner.built_for()).c_str());
             new (method) Preview(nv, m_, n_in, horizon, stride, inner.fresh());
           },
           nb::arg("nv"), nb::arg("m"), nb::arg("n_in"), nb::arg("horizon"), nb::arg("stride"),
           nb::arg("inner"))
      .def_ro("stages", &Preview::horizon_, "H, the stages each step plans over")
      .def_ro("stride", &Preview::stride_, "S, the samples a stage spans");
});

}  // namespace
}  // namespace prrr
