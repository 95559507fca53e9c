// The adapters of python_parts.hpp: each holds the Python part, calls it with the step's State
// and copies its answer into the step problem's rows.
#include "python_parts.hpp"

#include "bindings.hpp"

#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>

namespace prrr {

namespace {

nb::object state_of(State& state) { return nb::cast(&state, nb::rv_policy::reference); }

// what a part gave, checked against the size the step needs (Eigen does not check in Release)
template <typename Matrix>
Matrix sized(const nb::handle& part, const char* call, const char* name, nb::handle value,
             Eigen::Index rows, Eigen::Index cols) {
  Matrix found = nb::cast<Matrix>(value);
  if (found.rows() != rows || found.cols() != cols) {
    const std::string type = nb::cast<std::string>(part.type().attr("__name__"));
    throw std::invalid_argument(
        type + "." + call + " gave " + name + " of shape (" + std::to_string(found.rows()) +
        (cols == 1 ? "" : ", " + std::to_string(found.cols())) + "), the step needs (" +
        std::to_string(rows) + (cols == 1 ? "" : ", " + std::to_string(cols)) + ")");
  }
  return found;
}

class PythonTask : public Task {
 public:
  PythonTask(nb::object task, int n, VectorXd gain, double weight)
      : Task(n, std::move(gain), weight), task_(std::move(task)) {}

  void compute(State& state, int i, Eigen::Ref<VectorXd> e, Eigen::Ref<MatrixXd> J,
               Eigen::Ref<VectorXd> ff) override {
    nb::object rows = task_.attr("compute")(state_of(state), reference_, i);
    e = sized<VectorXd>(task_, "compute", "e", rows[0], n_rows, 1);
    J = sized<MatrixXd>(task_, "compute", "J_e", rows[1], n_rows, J.cols());
    ff = sized<VectorXd>(task_, "compute", "ff", rows[2], n_rows, 1);
  }
  nb::object reference_ = nb::none();

 private:
  nb::object task_;
};

class PythonTerm : public Term {
 public:
  PythonTerm(nb::object term, bool quadratic, bool linear, int nv)
      : term_(std::move(term)), quadratic_(quadratic), linear_(linear), A_(nv, nv), b_(nv) {}

  bool quadratic(State& state, double& s, const MatrixXd*& A) override {
    if (!quadratic_) return false;
    nb::object part = term_.attr("quadratic")(state_of(state));
    s = nb::cast<double>(part[0]);
    A_ = sized<MatrixXd>(term_, "quadratic", "A", part[1], A_.rows(), A_.cols());
    A = &A_;
    return true;
  }
  bool linear(State& state, double& r, const VectorXd*& b) override {
    if (!linear_) return false;
    nb::object part = term_.attr("linear")(state_of(state));
    r = nb::cast<double>(part[0]);
    b_ = sized<VectorXd>(term_, "linear", "b", part[1], b_.size(), 1);
    b = &b_;
    return true;
  }

 private:
  nb::object term_;
  const bool quadratic_, linear_;
  MatrixXd A_;
  VectorXd b_;
};

class PythonLimit : public BoxLimit {
 public:
  explicit PythonLimit(nb::object limit) : limit_(std::move(limit)) {}
  void bounds(const VectorXd& q, const VectorXd& previous, double dt, VectorXd& lo,
              VectorXd& hi) override {
    nb::object box = limit_.attr("bounds")(q, previous, dt);
    const Eigen::Index nv = lo.size();  // the step's box, allocated once
    lo = sized<VectorXd>(limit_, "bounds", "lo", box[0], nv, 1);
    hi = sized<VectorXd>(limit_, "bounds", "hi", box[1], nv, 1);
  }

 private:
  nb::object limit_;
};

class PythonInequality : public RowLimit {
 public:
  PythonInequality(nb::object limit, int n) : RowLimit(n), limit_(std::move(limit)) {}
  void rows(State& state, const VectorXd& previous, double dt, Eigen::Ref<MatrixXd> C,
            Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) override {
    nb::object rows = limit_.attr("rows")(state_of(state), previous, dt);
    C = sized<MatrixXd>(limit_, "rows", "C", rows[0], n_rows, C.cols());
    l = sized<VectorXd>(limit_, "rows", "l", rows[1], n_rows, 1);
    u = sized<VectorXd>(limit_, "rows", "u", rows[2], n_rows, 1);
  }

 private:
  nb::object limit_;
};

}  // namespace

std::unique_ptr<Task> python_task(nb::object task, int n_rows, VectorXd gain, double weight) {
  return std::make_unique<PythonTask>(std::move(task), n_rows, std::move(gain), weight);
}
std::unique_ptr<Term> python_term(nb::object term, bool quadratic, bool linear, int nv) {
  return std::make_unique<PythonTerm>(std::move(term), quadratic, linear, nv);
}
std::unique_ptr<BoxLimit> python_limit(nb::object limit) {
  return std::make_unique<PythonLimit>(std::move(limit));
}
std::unique_ptr<RowLimit> python_inequality(nb::object limit, int n_rows) {
  return std::make_unique<PythonInequality>(std::move(limit), n_rows);
}

bool set_python_reference(Task& task, nb::object reference) {
  auto* own = dynamic_cast<PythonTask*>(&task);
  if (own) own->reference_ = std::move(reference);
  return own != nullptr;
}

void bind_state(nb::module_& m) {
  nb::class_<pinocchio::SE3>(m, "Placement", "a frame's pose in the world (Pinocchio's SE3)")
      .def_prop_ro("translation",
                   [](const pinocchio::SE3& M) -> const Eigen::Vector3d& {
                     return M.translation();
                   },
                   nb::rv_policy::reference_internal, "(3,) [m]")
      .def_prop_ro("rotation",
                   [](const pinocchio::SE3& M) -> const Eigen::Matrix3d& { return M.rotation(); },
                   nb::rv_policy::reference_internal, "(3, 3)");
  nb::class_<State>(m, "KinematicState",
                    "A robot's kinematics and dynamics terms at one configuration, updated in "
                    "place: one Pinocchio pass, which every task, objective term and limit of "
                    "the step reads (the compiled loop hands its own to parts written in "
                    "Python). The arrays it returns are new ones: they never alias the core's.")
      .def("__init__",
           [](State* state, nb::handle robot) {
             const std::string archive =
                 nb::cast<std::string>(robot.attr("model").attr("saveToString")());
             new (state) State(std::make_shared<const pinocchio::Model>(load_model(archive)));
           },
           nb::arg("robot"), "the state of a robot (prrr_pin.Robot), at its neutral q")
      .def(
          "update",
          [](nb::handle self, const VectorXd& q) {
            State& state = nb::cast<State&>(self);
            if (q.size() != state.model.nq)
              throw nb::value_error(("q has " + std::to_string(q.size()) + " entries, the "
                                     "robot " + std::to_string(state.model.nq)).c_str());
            state.update(q);
            return nb::borrow(self);
          },
          nb::arg("q"),
          "move to q: joint placements and Jacobians (forward kinematics included), D(q) by "
          "CRBA, g(q) = dU/dq; returns the state")
      .def(
          "nonlinear_effects",
          [](State& state, const VectorXd& v) -> VectorXd { return state.nonlinear_effects(v); },
          nb::arg("v"), "h(q, v) = C(q, v) v + g(q) (nv,) [N m or N] at the last update's q")
      .def_prop_ro("q", [](const State& s) -> VectorXd { return s.q; },
                   "the configuration of the last update")
      .def_prop_ro("D", [](const State& s) -> MatrixXd { return s.D; },
                   "(nv, nv) joint-space inertia [kg, kg m^2]")
      .def_prop_ro("g", [](const State& s) -> VectorXd { return s.g; },
                   "(nv,) generalized gravity dU/dq [N or N m]")
      .def(
          "frame",
          [](State& state, int frame) {
            if (frame < 0 || frame >= state.model.nframes)
              throw nb::index_error("no such frame");
            pinocchio::SE3 pose = state.placement(frame);
            Matrix6x J6 = state.jacobian(frame);
            return nb::make_tuple(nb::cast(std::move(pose)), nb::cast(std::move(J6)));
          },
          nb::arg("frame_id"),
          "(the frame's pose in the world, its (6, nv) Jacobian, linear rows first, in "
          "world-aligned axes at its origin), computed once per update however many parts ask")
      .def("__getattr__", [](nb::handle, const std::string& name) -> nb::object {
        throw nb::attribute_error(
            ("the kinematic state has q, D, g, frame(frame_id) and nonlinear_effects(v), not " +
             name + " (Pinocchio's model and data stay in the core)")
                .c_str());
      });
}

}  // namespace prrr
