// The adapters of python_parts.hpp: each holds the Python part, calls it with the step's State
// and copies its answer into the step problem's rows.
#include "python_parts.hpp"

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

class PythonTask : public Copyable<PythonTask, Task> {
 public:
  PythonTask(nb::object task, int n, VectorXd gain, double weight)
      : Copyable(n, std::move(gain), weight), task_(std::move(task)) {}

  void compute(State& state, int i, Eigen::Ref<VectorXd> e, Eigen::Ref<MatrixXd> J,
               Eigen::Ref<VectorXd> ff) override {
    nb::gil_scoped_acquire gil;  // the loop runs without it
    nb::object rows = task_.attr("compute")(state_of(state), reference_, i);
    e = sized<VectorXd>(task_, "compute", "e", rows[0], n_rows, 1);
    J = sized<MatrixXd>(task_, "compute", "J_e", rows[1], n_rows, J.cols());
    ff = sized<VectorXd>(task_, "compute", "ff", rows[2], n_rows, 1);
  }
  nb::object reference_ = nb::none();

 private:
  nb::object task_;
};

class PythonTerm : public Copyable<PythonTerm, Term> {
 public:
  PythonTerm(nb::object term, bool quadratic, bool linear, int nv)
      : term_(std::move(term)), quadratic_(quadratic), linear_(linear), A_(nv, nv), b_(nv) {}

  bool quadratic(State& state, double& s, const MatrixXd*& A) override {
    if (!quadratic_) return false;
    nb::gil_scoped_acquire gil;  // the loop runs without it
    nb::object part = term_.attr("quadratic")(state_of(state));
    s = nb::cast<double>(part[0]);
    A_ = sized<MatrixXd>(term_, "quadratic", "A", part[1], A_.rows(), A_.cols());
    A = &A_;
    return true;
  }
  bool linear(State& state, double& r, const VectorXd*& b) override {
    if (!linear_) return false;
    nb::gil_scoped_acquire gil;  // the loop runs without it
    nb::object part = term_.attr("linear")(state_of(state));
    r = nb::cast<double>(part[0]);
    b_ = sized<VectorXd>(term_, "linear", "b", part[1], b_.size(), 1);
    b = &b_;
    return true;
  }
  // its value is its own value(steps), which the energy account adds along the run
  double value(State&, const VectorXd&) override { return 0.0; }

 private:
  nb::object term_;
  const bool quadratic_, linear_;
  MatrixXd A_;
  VectorXd b_;
};

class PythonLimit : public Copyable<PythonLimit, BoxLimit> {
 public:
  explicit PythonLimit(nb::object limit) : limit_(std::move(limit)) {}
  void bounds(const VectorXd& q, const VectorXd& previous, double dt, VectorXd& lo,
              VectorXd& hi) override {
    nb::gil_scoped_acquire gil;  // the loop runs without it
    nb::object box = limit_.attr("bounds")(q, previous, dt);
    const Eigen::Index nv = lo.size();  // the step's box, allocated once
    lo = sized<VectorXd>(limit_, "bounds", "lo", box[0], nv, 1);
    hi = sized<VectorXd>(limit_, "bounds", "hi", box[1], nv, 1);
  }

 private:
  nb::object limit_;
};

class PythonInequality : public Copyable<PythonInequality, RowLimit> {
 public:
  PythonInequality(nb::object limit, int n) : Copyable(n), limit_(std::move(limit)) {}
  void rows(State& state, const VectorXd& previous, double dt, Eigen::Ref<MatrixXd> C,
            Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) override {
    nb::gil_scoped_acquire gil;  // the loop runs without it
    nb::object rows = limit_.attr("rows")(state_of(state), previous, dt);
    C = sized<MatrixXd>(limit_, "rows", "C", rows[0], n_rows, C.cols());
    l = sized<VectorXd>(limit_, "rows", "l", rows[1], n_rows, 1);
    u = sized<VectorXd>(limit_, "rows", "u", rows[2], n_rows, 1);
  }

 private:
  nb::object limit_;
};

class PythonMethod : public Method {
 public:
  PythonMethod(nb::object method, int nv, int m, int n_in)
      : Method(nv, m, n_in), method_(std::move(method)) {}
  std::unique_ptr<Method> fresh() const override {
    return std::make_unique<PythonMethod>(method_, nv, m, n_in);
  }
  const StepResult& solve(const Problem& p) override {
    // the step's problem itself, read in place (the method may not keep it past the call)
    nb::gil_scoped_acquire gil;  // the loop runs without it
    nb::object answer = method_.attr("solve")(nb::cast(&p, nb::rv_policy::reference));
    result.qdot = sized<VectorXd>(method_, "solve", "qdot", answer.attr("qdot"), nv, 1);
    const int status = nb::cast<int>(answer.attr("status"));
    if (status < SOLVED || status > LIMITED)
      throw std::invalid_argument(nb::cast<std::string>(method_.type().attr("__name__")) +
                                  ".solve gave status " + std::to_string(status) +
                                  ", not a prrr_pin.Status");
    result.status = static_cast<Status>(status);
    result.alpha = nb::cast<double>(answer.attr("alpha"));
    result.iterations = nb::cast<int>(answer.attr("iterations"));
    result.solver_time = nb::cast<double>(answer.attr("solver_time"));
    return result;
  }

 private:
  nb::object method_;
};

}  // namespace

std::unique_ptr<Method> python_method(nb::object method, int nv, int m, int n_in) {
  return std::make_unique<PythonMethod>(std::move(method), nv, m, n_in);
}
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

}  // namespace prrr
