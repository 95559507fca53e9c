// The Python face of the core (prrr_pin._core): the constants, a Builder that takes the parts of
// an experiment one by one, and the Pipeline it builds, which runs a whole experiment or one
// step; the kinds of part and each built-in part are bound in files of their own
// (bindings.hpp).
#include <optional>
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include "bindings.hpp"
#include "python_parts.hpp"

namespace nb = nanobind;
using namespace prrr;

namespace {

// the parts of one pipeline, gathered in order, then moved into it
struct Builder {
  explicit Builder(const SharedModel& shared) : model(*shared.model) {}
  Builder(const Builder&) = delete;

  std::unique_ptr<Pipeline> build() {
    if (tasks.empty() || boxes.empty() || terms.empty() || !method)
      throw std::invalid_argument("a pipeline needs a task, an objective term, a box limit "
                                  "and a method");
    if (method->nv != model.nv || method->m != m() || method->n_in != n_in())
      throw std::invalid_argument(method->built_for() + "; the parts have " +
                                  std::to_string(model.nv) + ", " + std::to_string(m()) +
                                  " and " + std::to_string(n_in()));
    return std::make_unique<Pipeline>(std::move(model), std::move(tasks),
                                      Objective(std::move(terms)), std::move(boxes),
                                      std::move(rows), std::move(method));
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
  std::unique_ptr<Method> method;
  bool python_parts = false;  // a part written in Python: its objects are freed under the GIL
};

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
  bind_kinds(m);
  for (Binder bind : binders()) bind(m);  // the built-in parts, each in a file of its own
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
      .def(
          "take_energy",
          [](Run& r) {
            return std::make_tuple(VectorXd(std::move(r.kinetic)), VectorXd(std::move(r.potential)),
                                   RowMatrix(std::move(r.gravity)),
                                   VectorXd(std::move(r.objective)));
          },
          "(T, U, g, the objective): U at each sample, the others at each step, moved out of "
          "the run (arrays of their own, freed with them)")
      .def_ro("done", &Run::done);
  nb::class_<Pipeline>(m, "Pipeline")
      .def_ro("nv", &Pipeline::nv)
      .def_ro("m", &Pipeline::m)
      .def_prop_ro("phases", [](const Pipeline& p) {
        return std::vector<double>(p.phases, p.phases + kPhases);
      })
      .def_prop_ro("task_error", &Pipeline::task_error, nb::rv_policy::reference_internal)
      .def("integrate",
           nb::overload_cast<const VectorXd&, const VectorXd&, double>(&Pipeline::integrate,
                                                                        nb::const_),
           nb::arg("q"), nb::arg("qdot"), nb::arg("dt"),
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
             // the loop runs without the GIL (runs in threads go side by side); the calls
             // back into Python take it, as each part written in Python does
             auto set = [&](int k0, int k1) {
               nb::gil_scoped_acquire gil;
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
               nb::gil_scoped_acquire gil;
               if (PyErr_CheckSignals() != 0) {  // a handler raised (Ctrl-C): stop
                 PyErr_Clear();
                 return true;
               }
               return nb::cast<bool>(on_progress(k));  // true: stop with the steps done
             };
             nb::gil_scoped_release free;
             return p.run(q0, dt, n, set, report);
           },
           nb::arg("q0"), nb::arg("dt"), nb::arg("n"), nb::arg("refresh"), nb::arg("report"),
           "n steps of dt from q0 (Pipeline.run in cpp/src/core.hpp); ``report(k)`` at most "
           "a hundred times and a thousand a second, and at the end; true to stop");

  nb::class_<Dynamics>(m, "Dynamics")
      .def("__init__",
           [](Dynamics* d, const SharedModel& shared, std::vector<int> contact_frames,
              bool flat_contacts) {
             const pinocchio::Model& model = *shared.model;
             if (!contact_frames.empty() &&
                 (model.njoints < 2 || model.joints[1].shortname() != "JointModelFreeFlyer"))
               throw nb::value_error("contacts split the base's rows of a free-flyer robot");
             for (int f : contact_frames)
               if (f < 0 || f >= model.nframes) throw nb::index_error("no such frame");
             nb::gil_scoped_release free;  // the model's copy: runs in threads go on
             new (d) Dynamics(model, std::move(contact_frames), flat_contacts);
           },
           nb::arg("model"), nb::arg("contact_frames") = std::vector<int>{},
           nb::arg("flat_contacts") = false,
           "on a copy of the robot's model (Model), with the frames contacts hold (position "
           "rows, and orientation rows where flat)")
      .def_prop_ro("nv", [](const Dynamics& d) { return d.model.nv; })
      .def("states_along", &Dynamics::states_along, nb::arg("q"), nb::arg("qdot"),
           nb::arg("T").noconvert(), nb::arg("U").noconvert(), nb::arg("g").noconvert(),
           nb::call_guard<nb::gil_scoped_release>(),
           "T and g (N,) at the N steps, U (N + 1,) at the samples [J, N m], written into the "
           "given arrays")
      .def("account", &Dynamics::account, nb::arg("q"), nb::arg("qdot"),
           nb::arg("qdot_previous"), nb::arg("dt"), nb::arg("tau").noconvert(),
           nb::arg("power").noconvert(), nb::arg("forces").noconvert(),
           nb::call_guard<nb::gil_scoped_release>(),
           "tau, P and the contact forces (N, rows) of N steps after qdot_previous [N m, W, "
           "N], written into the given arrays")
      .def_prop_ro("njoints", [](const Dynamics& d) { return d.model.njoints; })
      .def("poses_along", &Dynamics::poses_along, nb::arg("q"), nb::arg("frame_id"),
           nb::arg("joints").noconvert(), nb::arg("frame").noconvert(),
           nb::arg("com").noconvert(), nb::call_guard<nb::gil_scoped_release>(),
           "the joints' and a frame's world poses and the centre of mass along "
           "configurations, written into the given arrays (F, 16 njoints), (F, 16), (F, 3)");

  m.def(
      "objective_along",
      [](const SharedModel& model, const std::vector<const Term*>& terms,
         const Eigen::Ref<const RowMatrix>& q, const Eigen::Ref<const RowMatrix>& qdot,
         const Eigen::Ref<const VectorXd>& qdot_previous, double dt, Eigen::Ref<VectorXd> out) {
        objective_along(model.model, terms, q, qdot, qdot_previous, dt, out);
      },
      nb::arg("model"), nb::arg("terms"), nb::arg("q"), nb::arg("qdot"),
      nb::arg("qdot_previous"), nb::arg("dt"), nb::arg("out").noconvert(),
      nb::call_guard<nb::gil_scoped_release>(),
      "the terms' summed value (N,) along N recorded steps after qdot_previous, written into "
      "out");

  // short (a chunk of samples at most): they keep the GIL
  m.def("circle_along", &circle_along, nb::arg("start"), nb::arg("radius"), nb::arg("omega"),
        nb::arg("phase"), nb::arg("a"), nb::arg("b"), nb::arg("t"), nb::arg("x").noconvert(),
        nb::arg("xdot").noconvert(),
        "a circle's x_d [m] and xd_d [m/s] (N, axes) at the N times t, written into x and xdot");
  m.def("sine_along", &sine_along, nb::arg("start"), nb::arg("amplitude"), nb::arg("period"),
        nb::arg("t"), nb::arg("x").noconvert(), nb::arg("xdot").noconvert(),
        "a sine's x_d [m] and xd_d [m/s] (N, axes) at the N times t, written into x and xdot");

  nb::class_<RunFigures>(m, "RunFigures")
      .def_ro("tracking_max", &RunFigures::tracking_max, "the largest |x - x_des| [m]")
      .def_ro("tracking_rms", &RunFigures::tracking_rms, "its root mean square over the samples")
      .def_ro("tracking_final", &RunFigures::tracking_final, "at the last sample")
      .def_ro("bound_violation_max", &RunFigures::bound_violation_max,
              "the most qdot went outside [qdot_min, qdot_max], 0 inside")
      .def_ro("status_counts", &RunFigures::status_counts, "the steps of each status")
      .def_ro("alpha_min", &RunFigures::alpha_min, "the least alpha (1 without steps)")
      .def_ro("iterations_max", &RunFigures::iterations_max, "the most iterations of a step")
      .def_ro("phase_median", &RunFigures::phase_median, "each phase's median time [s]")
      .def_ro("step_median", &RunFigures::step_median, "a whole step's median time [s]")
      .def_ro("step_p95", &RunFigures::step_p95, "its 95th percentile [s]");
  m.def("run_figures", &run_figures, nb::arg("x"), nb::arg("x_des"), nb::arg("qdot"),
        nb::arg("qdot_min"), nb::arg("qdot_max"), nb::arg("status"), nb::arg("alpha"),
        nb::arg("iterations"), nb::arg("step_time"), nb::arg("n_statuses"),
        nb::call_guard<nb::gil_scoped_release>(),
        "a recorded run's tracking, bound, status and step time figures (RunFigures), each "
        "array read once");
  nb::class_<EnergyFigures>(m, "EnergyFigures")
      .def_ro("kinetic_integral", &EnergyFigures::kinetic_integral, "sum T dt [J s]")
      .def_ro("kinetic_peak", &EnergyFigures::kinetic_peak, "the largest T [J]")
      .def_ro("kinetic_final", &EnergyFigures::kinetic_final, "T of the last step [J]")
      .def_ro("potential_change", &EnergyFigures::potential_change,
              "U at the end less at the start [J]")
      .def_ro("work", &EnergyFigures::work, "sum P dt [J]")
      .def_ro("positive_work", &EnergyFigures::positive_work,
              "sum over the chosen joints and the steps of max(tau_j v_j, 0) dt [J]")
      .def_ro("start_velocity_jump", &EnergyFigures::start_velocity_jump,
              "the largest |qd_0| component")
      .def_ro("joule_losses", &EnergyFigures::joule_losses,
              "sum of (tau_j / effort_j)^2 dt over the joints with an effort limit [s]")
      .def_ro("effort_ratio_peak", &EnergyFigures::effort_ratio_peak,
              "the largest |tau_j| / effort_j over those joints")
      .def_ro("torque_peak", &EnergyFigures::torque_peak, "each joint's largest |tau_j|");
  m.def("energy_figures", &energy_figures, nb::arg("T"), nb::arg("U"), nb::arg("power"),
        nb::arg("torque"), nb::arg("qdot"), nb::arg("dt"), nb::arg("effort_limit"),
        nb::arg("first"), nb::arg("last"), nb::call_guard<nb::gil_scoped_release>(),
        "an energy account's figures (EnergyFigures), positive work over the joints "
        "[first, last)");

  nb::class_<Builder>(m, "Builder")
      .def(nb::init<const SharedModel&>(), nb::arg("model"),
           nb::call_guard<nb::gil_scoped_release>(),
           "the parts on a copy of the robot's model (Model)")
      .def_prop_ro("nq", [](const Builder& b) { return b.model.nq; })
      .def_prop_ro("nv", [](const Builder& b) { return b.model.nv; })
      .def_prop_ro("nframes", [](const Builder& b) { return static_cast<int>(b.model.nframes); })
      .def("task", [](Builder& b, const Task& task) { b.tasks.push_back(task.copy()); },
           nb::arg("task"), "a built-in task (a copy of it)")
      .def("term", [](Builder& b, const Term& term) { b.terms.push_back(term.copy()); },
           nb::arg("term"), "a built-in objective term (a copy of it)")
      .def("limit", [](Builder& b, const BoxLimit& limit) { b.boxes.push_back(limit.copy()); },
           nb::arg("limit"), "a built-in box limit (a copy of it)")
      .def("inequality",
           [](Builder& b, const RowLimit& limit) { b.rows.push_back(limit.copy()); },
           nb::arg("limit"), "a built-in inequality limit (a copy of it)")
      .def("python_task",
           [](Builder& b, nb::object task, int n_rows, VectorXd gain, double weight) {
             b.python_parts = true;
             b.tasks.push_back(python_task(std::move(task), n_rows, std::move(gain), weight));
           },
           "a task written in Python (prrr_pin.step.tasks.Task), called from the compiled step")
      .def("python_term",
           [](Builder& b, nb::object term, bool quadratic, bool linear) {
             b.python_parts = true;
             b.terms.push_back(python_term(std::move(term), quadratic, linear, b.model.nv));
           },
           "an objective term written in Python (prrr_pin.step.objective.ObjectiveTerm), with the "
           "parts it defines")
      .def("python_limit",
           [](Builder& b, nb::object limit) {
             b.python_parts = true;
             b.boxes.push_back(python_limit(std::move(limit)));
           },
           "a box limit written in Python (prrr_pin.step.limits.Limit)")
      .def("python_inequality",
           [](Builder& b, nb::object limit, int n_rows) {
             b.python_parts = true;
             b.rows.push_back(python_inequality(std::move(limit), n_rows));
           },
           "an inequality limit written in Python (prrr_pin.step.limits.Inequality)")
      .def("method", [](Builder& b, const Method& method) { b.method = method.fresh(); },
           nb::arg("method"),
           "a built-in method (one of the same options that has solved nothing)")
      .def("python_method",
           [](Builder& b, nb::object method) {
             b.python_parts = true;
             b.method = python_method(std::move(method), b.model.nv, b.m(), b.n_in());
           },
           "a method written in Python (prrr_pin.step.methods.Method), for the parts added so far")
      .def("build",
           [](Builder& b) {
             // without the GIL where no part holds a Python object (a failed build frees the
             // parts it took)
             std::optional<nb::gil_scoped_release> free;
             if (!b.python_parts) free.emplace();
             return b.build();
           },
           "the pipeline of the parts and the method");

}
