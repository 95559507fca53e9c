// The step loop (prrr_pin.step.loop drives it): from q0, choose qd_k, integrate, record, N times.
#include <stdexcept>
#include <string>

#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

#include "proxqp.hpp"

namespace prrr {

namespace {

int total_rows(const std::vector<std::unique_ptr<Task>>& tasks) {
  int m = 0;
  for (const auto& task : tasks) m += task->n_rows;
  return m;
}
int total_rows(const std::vector<std::unique_ptr<RowLimit>>& limits) {
  int n = 0;
  for (const auto& limit : limits) n += limit->n_rows;
  return n;
}
}  // namespace

Problem::Problem(int nv, int m, int n_in)
    : W(MatrixXd::Zero(nv, nv)), J(MatrixXd::Zero(m, nv)), C(MatrixXd::Zero(n_in, nv)),
      c(VectorXd::Zero(nv)), v(VectorXd::Zero(m)), lower(VectorXd::Constant(nv, -kInf)),
      upper(VectorXd::Constant(nv, kInf)), l(VectorXd::Zero(n_in)), u(VectorXd::Zero(n_in)),
      weights(VectorXd::Ones(m)), weight(1.0) {}

void Problem::set_weights(const VectorXd& w) {
  if (w.size() != weights.size() || !(w.array() > 0.0).all())
    throw std::invalid_argument("task weights: " + std::to_string(weights.size()) +
                                " positive ones, one per task row");
  weights = w;
  weight.reset();
  if (w.size() && w.minCoeff() == w.maxCoeff()) weight = w[0];
}

Pipeline::Pipeline(pinocchio::Model model_, std::vector<std::unique_ptr<Task>> tasks,
                   Objective objective, std::vector<std::unique_ptr<BoxLimit>> boxes,
                   std::vector<std::unique_ptr<RowLimit>> rows, std::unique_ptr<Method> method)
    : model(std::move(model_)), nv(model.nv), m(total_rows(tasks)), state_(model),
      tasks_(std::move(tasks)), objective_(std::move(objective)), boxes_(std::move(boxes)),
      row_limits_(std::move(rows)), method_(std::move(method)),
      problem_(nv, m, total_rows(row_limits_)), lo_(nv), hi_(nv), box_lower_(nv), error_(m),
      ff_(m), gains_(m), error_ahead_(m) {
  VectorXd weights(m);
  int row = 0;
  for (const auto& task : tasks_) {  // the tasks' rows, stacked in order
    offsets_.push_back(row);
    weights.segment(row, task->n_rows).setConstant(task->weight);
    gains_.segment(row, task->n_rows) = task->gain;
    row += task->n_rows;
  }
  problem_.set_weights(weights);
  method_->attach(this);
}

VectorXd Pipeline::integrate(const VectorXd& q, const VectorXd& qdot, double dt) const {
  VectorXd out(model.nq);
  integrate(q, qdot, dt, out);
  return out;
}

void Pipeline::integrate(const VectorXd& q, const VectorXd& qdot, double dt,
                         VectorXd& out) const {
  displacement_.noalias() = qdot * dt;
  pinocchio::integrate(model, q, displacement_, out);
}

const StepResult& Pipeline::step(const VectorXd& q, const VectorXd& previous, double dt, int i) {
  using clock_type = std::chrono::steady_clock;
  const auto start = clock_type::now();
  sample_ = i;
  dt_ = dt;
  q_step_ = q;
  fill_tasks(q, previous, dt, i, problem_, error_);
  const auto got_terms = clock_type::now();
  fill_limits(q, previous, dt, problem_);
  const StepResult& result = method_->solve(problem_);
  const auto solved = clock_type::now();
  phases[0] = std::chrono::duration<double>(got_terms - start).count();
  phases[1] = std::chrono::duration<double>(solved - got_terms).count() - result.solver_time;
  phases[2] = result.solver_time;
  return result;
}

void Pipeline::fill_ahead(int ahead, const VectorXd& q, const VectorXd& previous, Problem& p) {
  int i = sample_ + ahead;  // held at the last sample every table task's reference has
  for (const auto& task : tasks_)
    if (const auto* table = dynamic_cast<const TableTask*>(task.get()))
      i = std::min(i, table->samples() - 1);
  fill_tasks(q, previous, dt_, std::max(i, sample_), p, error_ahead_);
  fill_limits(q, previous, dt_, p);
}

void Pipeline::fill_tasks(const VectorXd& q, const VectorXd& previous, double dt, int i,
                          Problem& p, VectorXd& error) {
  state_.update(q);
  state_.set_step(previous, dt);
  for (size_t t = 0; t < tasks_.size(); ++t) {
    Task& task = *tasks_[t];
    const int r = offsets_[t], n = task.n_rows;
    auto e = error.segment(r, n);
    task.compute(state_, i, e, p.J.middleRows(r, n), ff_.segment(r, n));
    p.v.segment(r, n) = ff_.segment(r, n) - task.gain.cwiseProduct(e);  // v = ff - K e
  }
}

void Pipeline::fill_limits(const VectorXd& q, const VectorXd& previous, double dt, Problem& p) {
  objective_.fill(state_, p.W, p.c);
  // the box: the first limit's bounds, each next one's clipped into the box so far
  boxes_.front()->bounds(q, previous, dt, p.lower, p.upper);
  for (size_t b = 1; b < boxes_.size(); ++b) {
    boxes_[b]->bounds(q, previous, dt, lo_, hi_);
    box_lower_ = p.lower;
    p.lower = lo_.cwiseMax(p.lower).cwiseMin(p.upper);
    p.upper = hi_.cwiseMax(box_lower_).cwiseMin(p.upper);
  }
  int row = 0;
  for (auto& limit : row_limits_) {
    limit->rows(state_, previous, dt, p.C.middleRows(row, limit->n_rows),
                p.l.segment(row, limit->n_rows), p.u.segment(row, limit->n_rows));
    row += limit->n_rows;
  }
}

Run Pipeline::run(const VectorXd& q0, double dt, int n,
                  const std::function<void(int, int)>& refresh,
                  const std::function<bool(int)>& report) {
  using clock_type = std::chrono::steady_clock;
  Run run;
  run.q.resize(n + 1, model.nq);
  run.qdot.resize(n, nv);
  run.qdot_min.resize(n, nv);
  run.qdot_max.resize(n, nv);
  run.task_error.resize(n + 1, m);
  run.step_time = RowMatrix::Zero(n, kPhases);
  run.status.resize(n);
  run.iterations.resize(n);
  run.alpha.resize(n);
  run.kinetic.resize(n);
  run.potential.resize(n + 1);
  run.gravity.resize(n, nv);
  run.objective.resize(n);
  run.q.row(0) = q0;
  VectorXd q = q0, next(model.nq), previous = VectorXd::Zero(nv);  // qd_-1 = 0: at rest
  int chunk = -1;  // the first sample of the references set
  auto sample = [&](int k) {  // sample k's row in the references, set where needed
    if (chunk < 0 || k < chunk || k >= chunk + kChunk) {
      chunk = k - k % kChunk;
      // and the samples a step looks ahead to
      refresh(chunk, std::min(chunk + kChunk + method_->horizon() - 1, n + 1));
    }
    return k - chunk;
  };
  const int report_every = std::max(1, n / 100);
  auto reported = clock_type::now();
  for (int k = 0; k < n; ++k) {
    const StepResult& result = step(q, previous, dt, sample(k));
    run.task_error.row(k) = error_.transpose();
    const auto solved = clock_type::now();
    integrate(q, result.qdot, dt, next);
    q.swap(next);
    const auto integrated = clock_type::now();
    run.q.row(k + 1) = q.transpose();
    run.qdot_min.row(k) = problem_.lower.transpose();
    run.qdot_max.row(k) = problem_.upper.transpose();
    run.qdot.row(k) = result.qdot.transpose();
    run.status[k] = static_cast<std::int8_t>(result.status);
    run.alpha[k] = result.alpha;
    run.iterations[k] = result.iterations;
    // the step's kinematic state at q_k (where the method looked ahead, it moved on: back)
    if (method_->horizon() > 1) state_.update(run.q.row(k).transpose());
    state_.set_step(previous, dt);  // the step's (a method looking ahead set others)
    run.objective[k] = objective_.value(state_, result.qdot);
    run.kinetic[k] = 0.5 * result.qdot.dot(state_.D * result.qdot);
    run.potential[k] = pinocchio::computePotentialEnergy(model, state_.data);
    run.gravity.row(k) = state_.g.transpose();
    previous = result.qdot;
    run.done = k + 1;
    for (int j = 0; j < 3; ++j) run.step_time(k, j) = phases[j];
    run.step_time(k, 3) = std::chrono::duration<double>(integrated - solved).count();
    const auto recorded = clock_type::now();
    run.step_time(k, 4) = std::chrono::duration<double>(recorded - integrated).count();
    if (k % report_every == 0 &&
        std::chrono::duration<double>(recorded - reported).count() >= kReportSpacing) {
      reported = recorded;
      if (report(k)) break;  // Ctrl-C: the steps done so far
    }
  }
  if (run.done == n) report(n);
  // the task error and U at the last sample
  state_.update(run.q.row(run.done).transpose());
  const int i = sample(run.done);
  for (size_t t = 0; t < tasks_.size(); ++t) {
    const int r = offsets_[t], nr = tasks_[t]->n_rows;
    tasks_[t]->compute(state_, i, error_.segment(r, nr), problem_.J.middleRows(r, nr),
                       ff_.segment(r, nr));
  }
  run.task_error.row(run.done) = error_.transpose();
  run.potential[run.done] = pinocchio::computePotentialEnergy(model, state_.data);
  return run;
}

}  // namespace prrr
