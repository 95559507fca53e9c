// prrr_pin's compiled core: what every part of a step builds on, implemented here alone and
// bound under its Python name: the kinematic state, the kinds of part (each built-in part a
// file of its kind's folder), the step problem and the pipeline that runs a step.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/spatial/explog.hpp>

#include "constants.hpp"

namespace prrr {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Matrix6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Statuses = Eigen::Matrix<std::int8_t, Eigen::Dynamic, 1>;  // a Status each step
constexpr double kInf = std::numeric_limits<double>::infinity();


// model.cpp: the model of Pinocchio's text archive ``archive`` (pin.Model.saveToString)
pinocchio::Model load_model(const std::string& archive);

// dynamics.cpp: the energy account's dynamics (prrr_pin.step.energy.account) along recorded
// steps (row k of each array: step k) and, on a free-flyer base held by contacts, the contact
// forces f_k that supply its rows of tau:
//   J_c,base^T f = tau_base (the least-norm f),  tau <- tau - J_c^T f,
// J_c the held frames' Jacobians (world-aligned; linear rows, and angular for flat contacts)
class Dynamics {
 public:
  explicit Dynamics(pinocchio::Model model, std::vector<int> contact_frames = {},
                    bool flat_contacts = false);
  // T_k = 1/2 qd_k^T D(q_k) qd_k and g(q_k) at the steps of qdot (n rows), U(q_k) at the
  // samples of q (n + 1 rows), where the loop did not give them (Run)
  void states_along(const Eigen::Ref<const RowMatrix>& q,
                    const Eigen::Ref<const RowMatrix>& qdot, Eigen::Ref<VectorXd> T,
                    Eigen::Ref<VectorXd> U, Eigen::Ref<RowMatrix> g);
  // the torques and the power of steps after qdot_previous (qd_-1, zero at a run's start):
  //   v_k = (qd_k-1 + qd_k) / 2,  a_k = (qd_k - qd_k-1) / dt,
  //   tau_k = rnea(q_k, v_k, a_k) less what the contacts supply (f_k),  P_k = tau_k^T v_k
  void account(const Eigen::Ref<const RowMatrix>& q, const Eigen::Ref<const RowMatrix>& qdot,
               const Eigen::Ref<const VectorXd>& qdot_previous, double dt,
               Eigen::Ref<RowMatrix> tau, Eigen::Ref<VectorXd> power,
               Eigen::Ref<RowMatrix> forces);
  // the poses along a run (prrr_pin.step.paths.poses_along): row k of joints (njoints 4x4
  // matrices), frame (one) and com (the centre of mass [m])
  void poses_along(const Eigen::Ref<const RowMatrix>& q, int frame_id,
                   Eigen::Ref<RowMatrix> joints, Eigen::Ref<RowMatrix> frame,
                   Eigen::Ref<RowMatrix> com);
  const pinocchio::Model model;
  const std::vector<int> contact_frames;
  const bool flat_contacts;
 private:
  pinocchio::Data data_;
  MatrixXd Jc_;   // (rows, nv) the held frames' Jacobians at a step
  Matrix6x J6_;
  Eigen::CompleteOrthogonalDecomposition<MatrixXd> base_rows_;  // of J_c,base^T
  VectorXd f_, v_, a_;
  // tau_k and f_k at q_k, v, a into row k of tau and forces
  void torque(Eigen::Index k, const Eigen::Ref<const RowMatrix>& q, const VectorXd& v,
              const VectorXd& a, Eigen::Ref<RowMatrix> tau, Eigen::Ref<RowMatrix> forces);
};

// figures.cpp: a recorded run's figures, each in one pass over its arrays (the summary's
// metrics: prrr_pin.app.results.metrics and prrr_pin.step.energy.energy_metrics name them)
struct RunFigures {
  double tracking_max = 0.0, tracking_rms = 0.0, tracking_final = 0.0;  // |x - x_des| [m]
  double bound_violation_max = 0.0;     // the most qdot went outside [qdot_min, qdot_max]
  std::vector<int64_t> status_counts;   // the steps of each status
  double alpha_min = 1.0;               // 1 without steps
  int iterations_max = 0;
  VectorXd phase_median;                // each phase's median time [s] (zero without steps)
  double step_median = 0.0, step_p95 = 0.0;  // a whole step's [s]
};
RunFigures run_figures(const Eigen::Ref<const RowMatrix>& x,
                       const Eigen::Ref<const RowMatrix>& x_des,
                       const Eigen::Ref<const RowMatrix>& qdot,
                       const Eigen::Ref<const RowMatrix>& qdot_min,
                       const Eigen::Ref<const RowMatrix>& qdot_max,
                       const Eigen::Ref<const Statuses>& status,
                       const Eigen::Ref<const VectorXd>& alpha,
                       const Eigen::Ref<const Eigen::VectorXi>& iterations,
                       const Eigen::Ref<const RowMatrix>& step_time, int n_statuses);
// the energy account's, over n steps of dt: T and the power P (n,), U (n + 1,), tau and qdot
// (n, nv); positive work over the joints [first, last) alone; the Joule losses and the effort
// ratio over the joints with a finite effort limit (none without one)
struct EnergyFigures {
  double kinetic_integral = 0.0, kinetic_peak = 0.0, kinetic_final = 0.0;
  double potential_change = 0.0, work = 0.0, positive_work = 0.0, start_velocity_jump = 0.0;
  std::optional<double> joule_losses, effort_ratio_peak;
  VectorXd torque_peak;  // max_k |tau_k,j| of each joint
};
EnergyFigures energy_figures(const Eigen::Ref<const VectorXd>& T,
                             const Eigen::Ref<const VectorXd>& U,
                             const Eigen::Ref<const VectorXd>& power,
                             const Eigen::Ref<const RowMatrix>& torque,
                             const Eigen::Ref<const RowMatrix>& qdot, double dt,
                             const Eigen::Ref<const VectorXd>& effort_limit, int first,
                             int last);

// trajectories.cpp: the periodic paths at times t (prrr_pin.step.trajectories), row k of x
// [m] and xdot [m/s] at t[k]:
//   a circle through start in the plane of task axes a, b, angle phase + omega t [rad]:
//     x_a = start_a + radius (cos(angle) - cos(phase)), x_b likewise with sin, the others start;
//   a sine, x = start + amplitude (1 - cos(2 pi t / period)) / 2
void circle_along(const VectorXd& start, double radius, double omega, double phase, int a,
                  int b, const Eigen::Ref<const VectorXd>& t, Eigen::Ref<RowMatrix> x,
                  Eigen::Ref<RowMatrix> xdot);
void sine_along(const VectorXd& start, const VectorXd& amplitude, double period,
                const Eigen::Ref<const VectorXd>& t, Eigen::Ref<RowMatrix> x,
                Eigen::Ref<RowMatrix> xdot);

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
  // the centre of mass [m] and its (3, nv) Jacobian, both in the world, computed once per update
  const Eigen::Vector3d& com() const;
  const Eigen::Matrix<double, 3, Eigen::Dynamic>& com_jacobian() const;

  // the step it is at: from q after the joint velocity qdot_previous, for dt seconds (set by
  // the loop before the parts run; a term that reads them is linear in the step's torque)
  void set_step(const VectorXd& previous, double step_dt);

  const pinocchio::Model& model;
  pinocchio::Data data;
  VectorXd q, g;  // g(q) = dU/dq [N or N m]
  MatrixXd D;     // joint-space inertia, both triangles
  const MatrixXd identity;  // I (nv, nv)
  VectorXd qdot_previous;   // [rad/s or m/s], zero before the first step
  double dt = 0.0;          // [s], 0 until set_step
 private:
  void place(int frame);
  std::shared_ptr<const pinocchio::Model> owned_;  // the model, where the state holds it
  std::vector<long> placed_;  // the update a frame was last placed in
  std::vector<Matrix6x> jacobians_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> com_jacobian_;
  long updates_ = 0;
};

// a frame's orientation error against R_des, the rows of the orientation task and of a flat
// contact: e = log3(R_err) [rad] and J_e = Jlog3(R_err) R^T J_w, R_err = R_des^T R, J_w the
// frame Jacobian's angular rows; returns Jlog3(R_err)
// (R_des taken as the caller stores it, a row-major map: its products round as the caller's)
template <class Rotation>
Eigen::Matrix3d orientation_rows(State& state, int frame,
                                 const Eigen::MatrixBase<Rotation>& R_des,
                                 Eigen::Ref<VectorXd> e, Eigen::Ref<MatrixXd> J) {
  const Eigen::Matrix3d& R = state.placement(frame).rotation();
  const Eigen::Matrix3d R_err = R_des.transpose() * R;
  Eigen::Matrix3d Jlog;
  pinocchio::Jlog3(R_err, Jlog);
  e = pinocchio::log3(R_err);
  const Eigen::Matrix3d JlogRt = Jlog * R.transpose();  // first: no (3, nv) temporary
  J.noalias() = JlogRt * state.jacobian(frame).bottomRows<3>();
  return Jlog;
}

// The kinds of part: a task, an objective term, a box limit, a row limit and (below) a
// method. Each built-in part is one file of its kind's folder (tasks/, objective/, limits/,
// methods/) that holds its class, its computation and its Python face (parts.hpp); copy() makes
// another of its own type, the pipeline's copy (Copyable).

// prrr_pin.step.tasks: rows J_e qd = ff - K e, e = actual - desired
class Task {
 public:
  Task(int n_rows, VectorXd gain, double weight);
  virtual ~Task() = default;
  virtual std::unique_ptr<Task> copy() const = 0;
  // its rows at sample ``i`` of its reference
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
  int samples() const { return static_cast<int>(first_.rows()); }  // rows of its reference
 private:
  RowMatrix first_, second_;
};

// a task whose rows are a point on chosen world axes (a frame's origin, the centre of mass):
//   e = p(q) - p_d on the axes,  J_e = those rows of dp/dq,  ff = pd_d;
// a sample of its reference is p_d (rows) [m] and pd_d [m/s]
class PointTask : public TableTask {
 public:
  PointTask(std::vector<int> a, VectorXd gain, double weight)
      : TableTask(static_cast<int>(a.size()), std::move(gain), weight), axes(std::move(a)) {}
  void compute_at(State& state, Row p_des, Row pdot_des, Eigen::Ref<VectorXd> e,
                  Eigen::Ref<MatrixXd> J, Eigen::Ref<VectorXd> ff) final {
    const Eigen::Vector3d& p = point(state);
    const Eigen::Ref<const MatrixXd> Jp = point_jacobian(state);
    for (int r = 0; r < n_rows; ++r) {
      e[r] = p[axes[r]] - p_des[r];
      J.row(r) = Jp.row(axes[r]);
      ff[r] = pdot_des[r];
    }
  }
  const std::vector<int> axes;  // indices into x, y, z

 protected:
  virtual const Eigen::Vector3d& point(State& state) = 0;  // [m], in the world
  virtual Eigen::Ref<const MatrixXd> point_jacobian(State& state) = 0;  // (3, nv) dp/dq
};

// prrr_pin.step.objective: a term's part of W as s A and of c as r b, where it has one
class Term {
 public:
  virtual ~Term() = default;
  virtual std::unique_ptr<Term> copy() const = 0;
  virtual bool quadratic(State&, double& s, const MatrixXd*& A) { return false; }
  virtual bool linear(State&, double& r, const VectorXd*& b) { return false; }
  // its value at the step's qd, the state at the step (q_k after qd_k-1 for dt): what the
  // energy account records as the objective, the term written out whole (no constant left
  // out, as the parts leave it)
  virtual double value(State& state, const VectorXd& qdot) = 0;
};

class Objective {  // the sum of prrr_pin.step.objective.Objective
 public:
  explicit Objective(std::vector<std::unique_ptr<Term>> terms);
  void fill(State& state, MatrixXd& W, VectorXd& c);
  double value(State& state, const VectorXd& qdot);  // the sum of the terms' values
 private:
  std::vector<std::unique_ptr<Term>> terms_;
};

// kinds.cpp: the objective's value (Objective::value) along recorded steps after qdot_previous
// (qd_-1, zero at a run's start) into ``out``, on a state of the model's own, where the loop
// did not record it
void objective_along(std::shared_ptr<const pinocchio::Model> model,
                     const std::vector<const Term*>& terms, const Eigen::Ref<const RowMatrix>& q,
                     const Eigen::Ref<const RowMatrix>& qdot,
                     const Eigen::Ref<const VectorXd>& qdot_previous, double dt,
                     Eigen::Ref<VectorXd> out);

// prrr_pin.step.limits: box limits combine in order, row limits stack
class BoxLimit {
 public:
  virtual ~BoxLimit() = default;
  virtual std::unique_ptr<BoxLimit> copy() const = 0;
  // its box for the step from q after qdot_previous, written whole into lo and hi (the
  // pipeline clips it into the box of the limits before it)
  virtual void bounds(const VectorXd& q, const VectorXd& qdot_previous, double dt,
                      VectorXd& lo, VectorXd& hi) = 0;
};
class RowLimit {
 public:
  explicit RowLimit(int n) : n_rows(n) {}
  virtual ~RowLimit() = default;
  virtual std::unique_ptr<RowLimit> copy() const = 0;
  virtual void rows(State& state, const VectorXd& qdot_previous, double dt,
                    Eigen::Ref<MatrixXd> C, Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) = 0;
  const int n_rows;
};
// the finite position limits: velocity row v_index[i] limits q entry q_index[i]
struct PositionLimits {
  std::vector<int> q_index, v_index;
  VectorXd lower, upper;
};

// a part of kind Base whose copy() is a copy of itself: class P : public Copyable<P, Task>
template <class Self, class Base>
class Copyable : public Base {
 public:
  using Base::Base;
  auto copy() const -> decltype(std::declval<const Base&>().copy()) override {
    return std::make_unique<Self>(static_cast<const Self&>(*this));
  }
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

// a method (methods/): its answer to one step's problem, for nv joints, m task rows and
// n_in inequality rows
// what a method that looks ahead fills its later stages from: the step's parts at a predicted
// state, ``ahead`` samples after the step's (the pipeline)
class StageFiller {
 public:
  virtual ~StageFiller() = default;
  // the step's problem at q after qdot_previous, the tasks ``ahead`` samples on (held at the
  // last sample the references have)
  virtual void fill_ahead(int ahead, const VectorXd& q, const VectorXd& qdot_previous,
                          Problem& p) = 0;
  virtual VectorXd integrate(const VectorXd& q, const VectorXd& qdot, double dt) const = 0;
  virtual const VectorXd& gains() const = 0;  // (m,) the task rows' K [1/s]
  virtual double step_dt() const = 0;         // the step's dt [s]
  virtual const VectorXd& step_configuration() const = 0;  // the step's q
};

class Method {
 public:
  Method(int nv, int m, int n_in) : nv(nv), m(m), n_in(n_in) { result.qdot = VectorXd::Zero(nv); }
  virtual ~Method() = default;
  virtual const StepResult& solve(const Problem& problem) = 0;
  // how many samples of the references a step reads (1: its own), and the pipeline that
  // fills the later ones
  virtual int horizon() const { return 1; }
  virtual void attach(StageFiller*) {}
  // a method of the same options that has solved nothing: a pipeline's own
  virtual std::unique_ptr<Method> fresh() const = 0;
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
  Statuses status;
  Eigen::VectorXi iterations;
  VectorXd alpha;
  // from each step's kinematic state: T_k = 1/2 qd_k^T D qd_k [J] and g(q_k) at the steps, U(q_k)
  // [J] at the samples (the last one's with the last task error), which the energy account
  // takes instead of computing them again (moved out of the run: they go with the account's
  // use of them)
  VectorXd kinetic, potential;
  RowMatrix gravity;
  VectorXd objective;  // the objective's value at each step's qd (Objective::value)
  int done = 0;  // steps run (fewer than asked where Ctrl-C stopped the run)
};

class Pipeline : public StageFiller {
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
  // [k0, k1); ``report(k)`` at most a hundred times and a thousand a second, and at the
  // end; true to stop (Ctrl-C)
  Run run(const VectorXd& q0, double dt, int n, const std::function<void(int, int)>& refresh,
          const std::function<bool(int)>& report);
  Task& task(int index) { return *tasks_.at(index); }
  int n_tasks() const { return static_cast<int>(tasks_.size()); }
  VectorXd integrate(const VectorXd& q, const VectorXd& qdot, double dt) const override;
  // q (+) qdot dt into out, another vector than q (the loop's, which allocates nothing)
  void integrate(const VectorXd& q, const VectorXd& qdot, double dt, VectorXd& out) const;
  void fill_ahead(int ahead, const VectorXd& q, const VectorXd& qdot_previous,
                  Problem& p) override;
  const VectorXd& gains() const override { return gains_; }
  double step_dt() const override { return dt_; }
  const VectorXd& step_configuration() const override { return q_step_; }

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
  // the step's problem at q after previous, in two parts timed apart (the phases terms and
  // assembly): the state and the tasks' rows at sample i (their errors into ``error``), then
  // the objective terms, the box and the limits' rows
  void fill_tasks(const VectorXd& q, const VectorXd& previous, double dt, int i, Problem& p,
                  VectorXd& error);
  void fill_limits(const VectorXd& q, const VectorXd& previous, double dt, Problem& p);
  Problem problem_;
  // fill_limits': the next box limit's bounds, and the box's lower bounds before they are
  // applied
  VectorXd lo_, hi_, box_lower_;
  VectorXd error_, ff_, q_in_, previous_in_, gains_, error_ahead_, q_step_;
  mutable VectorXd displacement_;  // integrate's qdot dt
  int sample_ = 0;  // the step's sample
  double dt_ = 0.0;
};

}  // namespace prrr
