// prrr_pin's compiled core: the parts of a step and the step loop, implemented here alone and
// bound under their Python names: the kinematic state, the tasks, the objective terms, the
// limits, the step problem, the methods' base (the methods themselves: methods.hpp) and the
// pipeline that runs them.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include "constants.hpp"

namespace prrr {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Matrix6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
constexpr double kInf = std::numeric_limits<double>::infinity();


// model.cpp: the model of Pinocchio's text archive ``archive`` (pin.Model.saveToString)
pinocchio::Model load_model(const std::string& archive);

// dynamics.cpp: the energy account's dynamics (prrr_pin.step.energy.motion_dynamics), row k of
// each array a recorded step: T_k = 1/2 qd_k^T D qd_k, U(q_k), g(q_k), tau_k = rnea(q_k, v_k, a_k)
class Dynamics {
 public:
  explicit Dynamics(pinocchio::Model model);
  void along(const Eigen::Ref<const RowMatrix>& q, const Eigen::Ref<const RowMatrix>& qdot,
             const Eigen::Ref<const RowMatrix>& velocity,
             const Eigen::Ref<const RowMatrix>& acceleration, Eigen::Ref<VectorXd> T,
             Eigen::Ref<VectorXd> U, Eigen::Ref<RowMatrix> g, Eigen::Ref<RowMatrix> tau);
  // the poses along a run (prrr_pin.step.paths.poses_along): row k of joints (njoints 4x4 matrices)
  // and frame (one)
  void poses_along(const Eigen::Ref<const RowMatrix>& q, int frame_id,
                   Eigen::Ref<RowMatrix> joints, Eigen::Ref<RowMatrix> frame);
  const pinocchio::Model model;
 private:
  pinocchio::Data data_;
};

// state.cpp: the kinematic state of one step (prrr_pin.KinematicState), one Pinocchio pass at
// q that every part of the step reads
class State {
 public:
  explicit State(const pinocchio::Model& model);  // a pipeline's: its model outlives it
  explicit State(std::shared_ptr<const pinocchio::Model> model);  // one of its own model
  void update(const VectorXd& q);  // joint placements and Jacobians, D(q), g(q)
  // h(q, v) = C(q, v) v + g(q) [N m or N] at the last update's q (RNEA with zero acceleration)
  const VectorXd& nonlinear_effects(const VectorXd& v);
  // a frame's pose and its (6, nv) Jacobian (linear rows first, world-aligned axes at the
  // frame's origin), computed once per update
  const pinocchio::SE3& placement(int frame);
  const Matrix6x& jacobian(int frame);

  const pinocchio::Model& model;
  pinocchio::Data data;
  VectorXd q, g;  // g(q) = dU/dq [N or N m]
  MatrixXd D;     // joint-space inertia, both triangles
 private:
  void place(int frame);
  std::shared_ptr<const pinocchio::Model> owned_;  // the model, where the state holds it
  std::vector<long> placed_;  // the update a frame was last placed in
  std::vector<Matrix6x> jacobians_;
  long updates_ = 0;
};

// tasks.cpp: prrr_pin.step.tasks; rows J_e qd = ff - K e, e = actual - desired. A task reads sample
// ``i`` of its reference, two tables with a row per sample
class Task {
 public:
  Task(int n_rows, VectorXd gain, double weight);
  virtual ~Task() = default;
  virtual void compute(State& state, int i, Eigen::Ref<VectorXd> e, Eigen::Ref<MatrixXd> J,
                       Eigen::Ref<VectorXd> ff) = 0;

  const int n_rows;
  const VectorXd gain;  // (n_rows,) K [1/s]
  const double weight;  // the soft methods' weight of its rows
};

// a task whose reference is two tables with a row per sample, its rows computed from one
// sample's two rows (``first``, ``second``)
class TableTask : public Task {
 public:
  using Task::Task;
  using Row = Eigen::Ref<const Eigen::RowVectorXd>;
  void compute(State& state, int i, Eigen::Ref<VectorXd> e, Eigen::Ref<MatrixXd> J,
               Eigen::Ref<VectorXd> ff) final {
    compute_at(state, first_.row(i), second_.row(i), e, J, ff);
  }
  virtual void compute_at(State& state, Row first, Row second, Eigen::Ref<VectorXd> e,
                          Eigen::Ref<MatrixXd> J, Eigen::Ref<VectorXd> ff) = 0;
  void set_reference(RowMatrix first, RowMatrix second);
 private:
  RowMatrix first_, second_;
};

// the built-in tasks, bound under their Python names (prrr_pin.FramePosition, ...):
// e = x(q) - x_d on world axes ``axes``, J_e = the frame Jacobian's linear rows, ff = xd_d;
// a sample is x_d (rows) [m] and xd_d [m/s]
class FramePosition : public TableTask {
 public:
  FramePosition(int frame_id, std::vector<int> axes, VectorXd gain, double weight);
  void compute_at(State& state, Row first, Row second, Eigen::Ref<VectorXd> e,
                  Eigen::Ref<MatrixXd> J, Eigen::Ref<VectorXd> ff) override;
  const int frame_id;
  const std::vector<int> axes;
};
// e = log3(R_d^T R), J_e = Jlog3(R_d^T R) R^T J_w, ff = Jlog3(R_d^T R) R^T R_d w_d; a sample is
// R_d (9, row-major) and w_d (3) [rad/s] in R_d's axes
class FrameOrientation : public TableTask {
 public:
  FrameOrientation(int frame_id, VectorXd gain, double weight);
  void compute_at(State& state, Row first, Row second, Eigen::Ref<VectorXd> e,
                  Eigen::Ref<MatrixXd> J, Eigen::Ref<VectorXd> ff) override;
  const int frame_id;
};

// objective.cpp: prrr_pin.step.objective; a term's part of W as s A and of c as r b
class Term {
 public:
  virtual ~Term() = default;
  virtual bool quadratic(State&, double& s, const MatrixXd*& A) { return false; }
  virtual bool linear(State&, double& r, const VectorXd*& b) { return false; }
};
// the built-in terms, bound under their Python names (prrr_pin.Kinetic, ...): the kinetic
// term wk/2 qd^T D(q) qd (paper eq. 1), W part wk D(q), or wk I with the identity metric
class Kinetic : public Term {
 public:
  Kinetic(double wk, bool mass_metric);
  bool quadratic(State& state, double& s, const MatrixXd*& A) override;
  const double wk;
  const bool mass_metric;
 private:
  MatrixXd identity_;
};
// the gravity potential's rate wp g(q)^T qd = wp dU/dt (paper eq. 1): c part wp g(q)
class Potential : public Term {
 public:
  explicit Potential(double wp) : wp(wp) {}
  bool linear(State& state, double& r, const VectorXd*& b) override;
  const double wp;
};
// weight/2 |qd - gain (q_ref (-) q)|^2: W part weight I, c part -weight gain (q_ref (-) q)
class Posture : public Term {
 public:
  Posture(VectorXd q_ref, double weight, double gain);
  bool quadratic(State& state, double& s, const MatrixXd*& A) override;
  bool linear(State& state, double& r, const VectorXd*& b) override;
  const VectorXd q_ref;
  const double weight, gain;
 private:
  MatrixXd identity_;
  VectorXd back_;
};

class Objective {  // the sum of prrr_pin.step.objective.Objective
 public:
  explicit Objective(std::vector<std::unique_ptr<Term>> terms);
  void fill(State& state, MatrixXd& W, VectorXd& c);
 private:
  std::vector<std::unique_ptr<Term>> terms_;
};

// limits.cpp: prrr_pin.step.limits; box limits combine in order, row limits stack
class BoxLimit {
 public:
  virtual ~BoxLimit() = default;
  virtual void bounds(const VectorXd& q, const VectorXd& qdot_previous, double dt,
                      VectorXd& lo, VectorXd& hi) = 0;
};
class RowLimit {
 public:
  explicit RowLimit(int n) : n_rows(n) {}
  virtual ~RowLimit() = default;
  virtual void rows(State& state, const VectorXd& qdot_previous, double dt,
                    Eigen::Ref<MatrixXd> C, Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) = 0;
  const int n_rows;
};
// the finite position limits: velocity row v_index[i] limits q entry q_index[i]
struct PositionLimits {
  std::vector<int> q_index, v_index;
  VectorXd lower, upper;
};
// the built-in limits, bound under their Python names (prrr_pin.VelocityLimit, ...):
// qd_min <= qd <= qd_max, the same every step [m/s or rad/s]
class VelocityLimit : public BoxLimit {
 public:
  VelocityLimit(VectorXd qdot_min, VectorXd qdot_max);
  void bounds(const VectorXd& q, const VectorXd& previous, double dt, VectorXd& lo,
              VectorXd& hi) override;
  const VectorXd qdot_min, qdot_max;
};
// gain (q_lo - q) / dt <= qd <= gain (q_hi - q) / dt on the rows with finite position limits
class PositionLimit : public BoxLimit {
 public:
  PositionLimit(PositionLimits limits, int nv, double gain);
  void bounds(const VectorXd& q, const VectorXd& previous, double dt, VectorXd& lo,
              VectorXd& hi) override;
  const PositionLimits limits;
  const double gain;
 private:
  void scale(double dt);  // gain/dt times the limits, for steps of dt
  std::vector<int> q_of_row_;
  double dt_ = 0.0, scale_ = 0.0;
  VectorXd scaled_lower_, scaled_upper_, scaled_q_;
};
// |qd - qd_prev| <= qddot_max dt, and the braking bound toward the enforced position limits
class AccelerationLimit : public BoxLimit {
 public:
  AccelerationLimit(VectorXd qddot_max, PositionLimits limits, double position_gain);
  void bounds(const VectorXd& q, const VectorXd& previous, double dt, VectorXd& lo,
              VectorXd& hi) override;
  const VectorXd qddot_max;
  const PositionLimits limits;
  const double position_gain;
 private:
  const double margin_steps_;
};
// -1 <= tau_i / bound_i <= 1 with tau = D (qd - qd_prev) / dt + h(q, qd_prev), a row per joint
class TorqueLimit : public RowLimit {
 public:
  TorqueLimit(std::vector<int> joints, VectorXd bound);
  void rows(State& state, const VectorXd& previous, double dt, Eigen::Ref<MatrixXd> C,
            Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) override;
  const std::vector<int> joints;  // the rows' joints
  const VectorXd bound;           // [N m or N]
};

// the problem of one step (prrr_pin.StepProblem) and a method's answer (prrr_pin.StepResult)
struct Rows {  // l <= C qd <= u
  const MatrixXd& C;
  const VectorXd& l;
  const VectorXd& u;
};
struct Problem {
  Problem(int nv, int m, int n_in);
  Problem(const Problem&) = delete;  // rows_ refers to its own C, l, u
  const Rows* rows() const { return C.rows() ? &rows_ : nullptr; }
  void set_weights(const VectorXd& w);  // each > 0
  MatrixXd W, J, C;
  VectorXd c, v, lower, upper, l, u, weights;
  std::optional<double> weight;  // the one weight of every row, none where they differ
 private:
  Rows rows_{C, l, u};
};
struct StepResult {
  VectorXd qdot;
  Status status = SOLVED;
  double alpha = 1.0;
  int iterations = 0;
  double solver_time = 0.0;  // [s]
};

// the exact routes a method takes where proxsuite stops short, called back in Python (scipy,
// prrr_pin.step.methods.exact); each returns nothing where it finds no solution
struct Exact {
  // box_least_squares(W, c, J, v, weights, lower, upper): the drift QP as BVLS
  std::function<std::optional<VectorXd>(const MatrixXd&, const VectorXd&, const MatrixXd&,
                                        const VectorXd&, const VectorXd&, const VectorXd&,
                                        const VectorXd&)> box_least_squares;
  // active_set_qp(H, g, lower, upper, start, A qd = b, rows): SLSQP
  std::function<std::optional<VectorXd>(const MatrixXd&, const VectorXd&, const VectorXd&,
                                        const VectorXd&, const VectorXd&, const MatrixXd*,
                                        const VectorXd*, const Rows*)> active_set_qp;
  // largest_scale(J, v, lower, upper, rows): (qd, alpha) by a linear program
  std::function<std::optional<std::pair<VectorXd, double>>(
      const MatrixXd&, const VectorXd&, const VectorXd&, const VectorXd&, const Rows*)>
      largest_scale;
  // closest_in_box(J, v, lower, upper): argmin |J qd - v| in the box, BVLS
  std::function<std::optional<VectorXd>(const MatrixXd&, const VectorXd&, const VectorXd&,
                                        const VectorXd&)> closest_in_box;
};

// a method (methods.hpp): its answer to one step's problem, for nv joints, m task rows and
// n_in inequality rows
class Method {
 public:
  Method(int nv, int m, int n_in) : nv(nv), m(m), n_in(n_in) { result.qdot = VectorXd::Zero(nv); }
  virtual ~Method() = default;
  virtual const StepResult& solve(const Problem& problem) = 0;
  // "the method was built for nv joints, m task rows and n_in inequality rows", for messages
  std::string built_for() const {
    return "the method was built for " + std::to_string(nv) + " joints, " + std::to_string(m) +
           " task rows and " + std::to_string(n_in) + " inequality rows";
  }
  const int nv, m, n_in;
 protected:
  const StepResult& failed();  // zero velocity, FAILED
  StepResult result;
};

// loop.cpp: the step loop (prrr_pin.step.loop.simulate drives it)
struct Run {
  RowMatrix q, qdot, qdot_min, qdot_max, task_error, step_time;
  Eigen::VectorXi status, iterations;
  VectorXd alpha;
  int done = 0;  // steps run (fewer than asked where Ctrl-C stopped the run)
};

class Pipeline {
 public:
  Pipeline(pinocchio::Model model, std::vector<std::unique_ptr<Task>> tasks, Objective objective,
           std::vector<std::unique_ptr<BoxLimit>> boxes,
           std::vector<std::unique_ptr<RowLimit>> rows, std::unique_ptr<Method> method);
  Pipeline(const Pipeline&) = delete;
  // one step from q after qdot_previous, the tasks at sample i of their references
  const StepResult& step(const VectorXd& q, const VectorXd& qdot_previous, double dt, int i);
  // the same, from arrays that are not Eigen's own (copied into buffers allocated once)
  const StepResult& step(Eigen::Ref<const VectorXd> q, Eigen::Ref<const VectorXd> qdot_previous,
                         double dt, int i) {
    q_in_ = q;
    previous_in_ = qdot_previous;
    return step(q_in_, previous_in_, dt, i);
  }
  const VectorXd& task_error() const { return error_; }  // the last step's, stacked
  // n steps of dt from q0; ``refresh(k0, k1)`` sets the tasks' references to samples
  // [k0, k1); ``report(k)`` about a hundred times, true to stop (Ctrl-C)
  Run run(const VectorXd& q0, double dt, int n, const std::function<void(int, int)>& refresh,
          const std::function<bool(int)>& report);
  Task& task(int index) { return *tasks_.at(index); }
  int n_tasks() const { return static_cast<int>(tasks_.size()); }
  VectorXd integrate(const VectorXd& q, const VectorXd& qdot, double dt) const;

  const pinocchio::Model model;
  const int nv, m;
  double phases[kPhases] = {};  // the last step's, kPhaseNames [s]
 private:
  State state_;
  std::vector<std::unique_ptr<Task>> tasks_;
  std::vector<int> offsets_;
  Objective objective_;
  std::vector<std::unique_ptr<BoxLimit>> boxes_;
  std::vector<std::unique_ptr<RowLimit>> row_limits_;
  std::unique_ptr<Method> method_;
  Problem problem_;
  VectorXd lo_, hi_, error_, ff_, q_in_, previous_in_;
};

}  // namespace prrr
