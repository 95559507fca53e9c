// The Python face of the core (prrr_pin._core): a Builder that takes the parts of an
// experiment one by one, and the Pipeline it builds, which runs a whole experiment or one step.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include "bindings.hpp"
#include "python_parts.hpp"

namespace nb = nanobind;
using namespace prrr;

namespace {

nb::object rows_of(const Rows* rows) {
  if (!rows) return nb::none();
  return nb::make_tuple(rows->C, rows->l, rows->u);
}

std::optional<VectorXd> vector_or_none(const nb::object& found) {
  if (found.is_none()) return std::nullopt;
  return nb::cast<VectorXd>(found);
}

// the exact routes, each a Python function of prrr_pin (scipy)
Exact exact_routes(nb::object routes) {
  Exact exact;
  nb::object box = routes.attr("box_least_squares"), active = routes.attr("active_set_qp"),
             largest = routes.attr("largest_scale"), closest = routes.attr("closest_in_box");
  exact.box_least_squares = [box](const MatrixXd& W, const VectorXd& c, const MatrixXd& J,
                                  const VectorXd& v, const VectorXd& w, const VectorXd& lo,
                                  const VectorXd& hi) {
    return vector_or_none(box(W, c, J, v, w, lo, hi));
  };
  exact.active_set_qp = [active](const MatrixXd& H, const VectorXd& g, const VectorXd& lo,
                                 const VectorXd& hi, const VectorXd& start, const MatrixXd* A,
                                 const VectorXd* b, const Rows* rows) {
    nb::object equality = nb::none();
    if (A) equality = nb::make_tuple(*A, *b);
    return vector_or_none(active(H, g, lo, hi, start, equality, rows_of(rows)));
  };
  exact.largest_scale = [largest](const MatrixXd& J, const VectorXd& v, const VectorXd& lo,
                                  const VectorXd& hi, const Rows* rows)
      -> std::optional<std::pair<VectorXd, double>> {
    nb::object found = largest(J, v, lo, hi, rows_of(rows));
    if (found.is_none()) return std::nullopt;
    return std::make_pair(nb::cast<VectorXd>(found[0]), nb::cast<double>(found[1]));
  };
  exact.closest_in_box = [closest](const MatrixXd& J, const VectorXd& v, const VectorXd& lo,
                                   const VectorXd& hi) {
    return vector_or_none(closest(J, v, lo, hi));
  };
  return exact;
}

// a method alone: the core's answer to one problem at a time (prrr_pin.compiled.method), or
// the method a Builder moves into its pipeline
struct Solver {
  Solver(std::unique_ptr<Method> m, int nv, int n_rows, int n_in)
      : method(std::move(m)), problem(nv, n_rows, n_in) {}
  Solver(const Solver&) = delete;
  const StepResult& solve(Eigen::Ref<const MatrixXd> W, Eigen::Ref<const VectorXd> c,
                          Eigen::Ref<const MatrixXd> J, Eigen::Ref<const VectorXd> v,
                          Eigen::Ref<const VectorXd> lower, Eigen::Ref<const VectorXd> upper,
                          Eigen::Ref<const MatrixXd> C, Eigen::Ref<const VectorXd> l,
                          Eigen::Ref<const VectorXd> u, Eigen::Ref<const VectorXd> weights) {
    if (!method) throw std::runtime_error("this method was moved into a pipeline");
    Problem& p = problem;
    p.W = W; p.c = c; p.J = J; p.v = v; p.lower = lower; p.upper = upper;
    p.C = C; p.l = l; p.u = u;
    p.set_weights(weights);
    return method->solve(p);
  }
  std::unique_ptr<Method> method;
  Problem problem;
};

// the parts of one pipeline, gathered in order, then moved into it with its method
struct Builder {
  explicit Builder(const std::string& archive) : model(load_model(archive)) {}
  Builder(const Builder&) = delete;

  std::unique_ptr<Pipeline> build(Solver& solver) {
    if (tasks.empty() || boxes.empty() || terms.empty() || !solver.method)
      throw std::invalid_argument("a pipeline needs a task, an objective term, a box limit "
                                  "and a method not yet in a pipeline");
    if (solver.problem.W.rows() != model.nv || solver.problem.J.rows() != m() ||
        solver.problem.C.rows() != n_in())
      throw std::invalid_argument("the method was built for other sizes than the parts'");
    return std::make_unique<Pipeline>(std::move(model), std::move(tasks),
                                      Objective(std::move(terms)), std::move(boxes),
                                      std::move(rows), std::move(solver.method));
  }
  int m() const {
    int n = 0;
    for (const auto& task : tasks) n += task->n_rows;
    return n;
  }
  int n_in() const {
    int n = 0;
    for (const auto& limit : rows) n += limit->n_rows;
    return n;
  }

  pinocchio::Model model;
  std::vector<std::unique_ptr<Task>> tasks;
  std::vector<std::unique_ptr<Term>> terms;
  std::vector<std::unique_ptr<BoxLimit>> boxes;
  std::vector<std::unique_ptr<RowLimit>> rows;
};

// a built-in part, copied into the builder's ``list`` of its kind
template <class T, auto list>
void add(Builder& b, const T& part) {
  (b.*list).push_back(std::make_unique<T>(part));
}

// a built-in task, whose reference is two tables
TableTask& table_task(Task& task) {
  auto* table = dynamic_cast<TableTask*>(&task);
  if (!table) throw std::invalid_argument("a Python task's reference is its reference(t)");
  return *table;
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "prrr_pin's compiled step loop";
  // constants.hpp, read by prrr_pin's Python from here
  nb::enum_<Status>(m, "Status", nb::is_arithmetic(), "what happened in one step")
      .value("SOLVED", SOLVED, "the method's problem solved as posed")
      .value("DAMPED", DAMPED,
             "analytic, near a singular configuration: damped, J qd = v only approximately")
      .value("SCALED", SCALED,
             "qp, J qd = v infeasible in the box: solved for the largest feasible alpha v")
      .value("FAILED", FAILED, "no solution; qdot is zero for this step")
      .value("LIMITED", LIMITED,
             "prioritized, J qd = v infeasible in the box: the closest task velocity it allows");
  m.attr("CHUNK") = kChunk;
  m.attr("PHASES") = nb::make_tuple(kPhaseNames[0], kPhaseNames[1], kPhaseNames[2],
                                    kPhaseNames[3], kPhaseNames[4]);
  static_assert(kPhases == 5, "PHASES above names each phase");
  m.attr("MARGIN") = kMargin;
  m.attr("FACE_TOL") = kFaceTol;
  m.attr("RESIDUAL_TOL") = kResidualTol;
  nb::dict settings;
#define PRRR_BIND(setting, value) settings[#setting] = value;
  PRRR_QP_SETTINGS(PRRR_BIND)
#undef PRRR_BIND
  m.attr("QP_SETTINGS") = settings;
  bind_state(m);
  bind_objective(m);
  bind_limits(m);
  bind_tasks(m);
  nb::class_<Run>(m, "Run")
      .def_ro("q", &Run::q)
      .def_ro("qdot", &Run::qdot)
      .def_ro("qdot_min", &Run::qdot_min)
      .def_ro("qdot_max", &Run::qdot_max)
      .def_ro("task_error", &Run::task_error)
      .def_ro("step_time", &Run::step_time)
      .def_ro("status", &Run::status)
      .def_ro("iterations", &Run::iterations)
      .def_ro("alpha", &Run::alpha)
      .def_ro("done", &Run::done);
  nb::class_<StepResult>(m, "StepResult")
      .def_ro("qdot", &StepResult::qdot, "(nv,) [rad/s or m/s]; overwritten by the next step")
      .def_prop_ro("status", [](const StepResult& r) { return static_cast<int>(r.status); })
      .def_ro("alpha", &StepResult::alpha)
      .def_ro("iterations", &StepResult::iterations)
      .def_ro("solver_time", &StepResult::solver_time);

  nb::class_<Pipeline>(m, "Pipeline")
      .def_ro("nv", &Pipeline::nv)
      .def_ro("m", &Pipeline::m)
      .def_prop_ro("phases", [](const Pipeline& p) {
        return std::vector<double>(p.phases, p.phases + kPhases);
      })
      .def_prop_ro("task_error", &Pipeline::task_error, nb::rv_policy::reference_internal)
      .def("integrate", &Pipeline::integrate, nb::arg("q"), nb::arg("qdot"), nb::arg("dt"),
           "q (+) qdot dt on the configuration manifold")
      .def("set_reference",
           [](Pipeline& p, int task, RowMatrix first, RowMatrix second) {
             table_task(p.task(task)).set_reference(std::move(first), std::move(second));
           },
           "a built-in task's reference: two tables with a row per sample")
      .def("set_reference",
           [](Pipeline& p, int task, nb::object reference) {
             if (!set_python_reference(p.task(task), std::move(reference)))
               throw std::invalid_argument("a built-in task's reference is two tables");
           },
           "a Python task's reference: its reference(t)")
      .def("step",
           nb::overload_cast<Eigen::Ref<const VectorXd>, Eigen::Ref<const VectorXd>, double, int>(
               &Pipeline::step),
           nb::arg("q"), nb::arg("qdot_previous"), nb::arg("dt"), nb::arg("sample"),
           nb::rv_policy::reference_internal,
           "one step from q after qdot_previous, the tasks at row ``sample`` of their references")
      .def("run",
           [](Pipeline& p, const VectorXd& q0, double dt, int n, nb::callable refresh,
              nb::callable on_progress) {
             auto set = [&](int k0, int k1) {
               // one per task: (first, second) tables, or a Python task's reference(t)
               nb::object references = refresh(k0, k1);
               for (int t = 0; t < p.n_tasks(); ++t) {
                 nb::object reference = references[t];
                 if (set_python_reference(p.task(t), reference)) continue;
                 table_task(p.task(t)).set_reference(nb::cast<RowMatrix>(reference[0]),
                                                     nb::cast<RowMatrix>(reference[1]));
               }
             };
             auto report = [&](int k) {
               if (PyErr_CheckSignals() != 0) {  // a handler raised (Ctrl-C): stop
                 PyErr_Clear();
                 return true;
               }
               return nb::cast<bool>(on_progress(k));  // true: stop with the steps done
             };
             return p.run(q0, dt, n, set, report);
           },
           nb::arg("q0"), nb::arg("dt"), nb::arg("n"), nb::arg("refresh"), nb::arg("report"),
           "n steps of dt from q0 (Pipeline.run in cpp/src/core.hpp); ``report(k)`` about a "
           "hundred times, true to stop");

  nb::class_<Dynamics>(m, "Dynamics")
      .def("__init__",
           [](Dynamics* d, const std::string& archive) { new (d) Dynamics(load_model(archive)); },
           nb::arg("model"), "the model of pin.Model.saveToString()")
      .def_prop_ro("nv", [](const Dynamics& d) { return d.model.nv; })
      .def("along", &Dynamics::along, nb::arg("q"), nb::arg("qdot"), nb::arg("velocity"),
           nb::arg("acceleration"), nb::arg("T").noconvert(), nb::arg("U").noconvert(),
           nb::arg("g").noconvert(), nb::arg("tau").noconvert(),
           "T, U, g, tau along recorded steps, written into the given arrays")
      .def_prop_ro("njoints", [](const Dynamics& d) { return d.model.njoints; })
      .def("poses_along", &Dynamics::poses_along, nb::arg("q"), nb::arg("frame_id"),
           nb::arg("joints").noconvert(), nb::arg("frame").noconvert(),
           "the joints' and a frame's world poses along configurations, written into the "
           "given arrays (F, 16 njoints) and (F, 16)");

  nb::class_<Builder>(m, "Builder")
      .def(nb::init<const std::string&>(), nb::arg("model"),
           "the parts on the model of pin.Model.saveToString()")
      .def_prop_ro("nq", [](const Builder& b) { return b.model.nq; })
      .def_prop_ro("nv", [](const Builder& b) { return b.model.nv; })
      .def_prop_ro("nframes", [](const Builder& b) { return static_cast<int>(b.model.nframes); })
      .def("task", &add<FramePosition, &Builder::tasks>, "a built-in task (a copy of it)")
      .def("task", &add<FrameOrientation, &Builder::tasks>)
      .def("term", &add<Kinetic, &Builder::terms>, "a built-in term (a copy of it)")
      .def("term", &add<Potential, &Builder::terms>)
      .def("term", &add<Posture, &Builder::terms>)
      .def("limit", &add<VelocityLimit, &Builder::boxes>, "a built-in box limit (a copy of it)")
      .def("limit", &add<PositionLimit, &Builder::boxes>)
      .def("limit", &add<AccelerationLimit, &Builder::boxes>)
      .def("inequality", &add<TorqueLimit, &Builder::rows>,
           "a built-in inequality limit (a copy of it)")
      .def("python_task",
           [](Builder& b, nb::object task, int n_rows, VectorXd gain, double weight) {
             b.tasks.push_back(python_task(std::move(task), n_rows, std::move(gain), weight));
           },
           "a task written in Python (prrr_pin.tasks.Task), called from the compiled step")
      .def("python_term",
           [](Builder& b, nb::object term, bool quadratic, bool linear) {
             b.terms.push_back(python_term(std::move(term), quadratic, linear, b.model.nv));
           },
           "an objective term written in Python (prrr_pin.objective.ObjectiveTerm), with the "
           "parts it defines")
      .def("python_limit",
           [](Builder& b, nb::object limit) { b.boxes.push_back(python_limit(std::move(limit))); },
           "a box limit written in Python (prrr_pin.limits.Limit)")
      .def("python_inequality",
           [](Builder& b, nb::object limit, int n_rows) {
             b.rows.push_back(python_inequality(std::move(limit), n_rows));
           },
           "an inequality limit written in Python (prrr_pin.limits.Inequality)")
      .def("build", &Builder::build, "the pipeline of the parts and the method");

  nb::class_<Solver>(m, "Solver")
      .def("solve", &Solver::solve, nb::rv_policy::reference_internal,
           "the method's answer to one problem (W, c, J, v, lower, upper, C, l, u, weights)");
  m.def("analytic", [](int nv, int m_, double singular_tol) {
    return std::make_unique<Solver>(analytic(nv, m_, singular_tol), nv, m_, 0);
  });
  m.def("drift_qp", [](int nv, int m_, int n_in, nb::object exact) {
    return std::make_unique<Solver>(drift_qp(nv, m_, n_in, exact_routes(exact)), nv, m_, n_in);
  });
  m.def("bounded_qp", [](int nv, int m_, int n_in, bool smooth, nb::object exact) {
    return std::make_unique<Solver>(bounded_qp(nv, m_, n_in, smooth, exact_routes(exact)), nv,
                                    m_, n_in);
  });
  m.def("prioritized", [](int nv, int m_, int n_in, nb::object exact) {
    return std::make_unique<Solver>(prioritized(nv, m_, n_in, exact_routes(exact)), nv, m_,
                                    n_in);
  });
}
