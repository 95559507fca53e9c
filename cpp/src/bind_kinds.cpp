// The kinds' Python face: the base of each kind of part (prrr_pin._core.Task, Term, BoxLimit,
// RowLimit, Method) with the computation every part of that kind has, callable from Python (the
// tests and your own code call it), the step problem (prrr_pin.StepProblem) and a method's
// answer (prrr_pin.StepResult).
#include <string>

#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "bindings.hpp"

namespace prrr {

std::vector<Binder>& binders() {
  static std::vector<Binder> all;  // filled by the parts' files as the module loads
  return all;
}

namespace {

using Table = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;

// sample i of a reference table (a row per sample, any shape after it), without a copy
Eigen::Map<const Eigen::RowVectorXd> sample(const Table& table, int i) {
  const Eigen::Index samples = table.ndim() ? static_cast<Eigen::Index>(table.shape(0)) : 0;
  if (i < 0 || i >= samples)
    throw nb::index_error(("sample " + std::to_string(i) + " of a reference with " +
                           std::to_string(samples)).c_str());
  const Eigen::Index width = static_cast<Eigen::Index>(table.size()) / samples;
  return {table.data() + i * width, width};
}

// (e (n_rows,), J_e (n_rows, nv), ff (n_rows,)) at the state's q and sample i of the
// reference (first, second), new arrays
nb::tuple rows_at(TableTask& task, State& state, nb::tuple reference, int i) {
  const Table first = nb::cast<Table>(reference[0]), second = nb::cast<Table>(reference[1]);
  VectorXd e(task.n_rows), ff(task.n_rows);
  MatrixXd J(task.n_rows, state.model.nv);
  task.compute_at(state, sample(first, i), sample(second, i), e, J, ff);
  return nb::make_tuple(e, J, ff);
}

constexpr const char* kCompute =
    "(e, J_e, ff) at the state's q and sample i of ``reference`` (as ``reference(t)`` gives "
    "it), new arrays: the rows J_e qd = ff - K e";

std::string shape(Eigen::Index rows, Eigen::Index cols, bool matrix) {
  return "(" + std::to_string(rows) + (matrix ? ", " + std::to_string(cols) : "") + ")";
}

// a problem's array, read in place (a view of the problem's own) and set whole, to its shape
template <class T, T Problem::*member>
void array(nb::class_<Problem>& problem, const char* name, const char* doc) {
  problem.def_prop_rw(
      name, [](Problem& p) -> T& { return p.*member; },
      [name](Problem& p, nb::ndarray<const double, nb::c_contig, nb::device::cpu> value) {
        T& own = p.*member;
        constexpr bool matrix = T::ColsAtCompileTime != 1;
        const bool fits = value.ndim() == (matrix ? 2 : 1) && value.shape(0) == own.rows() &&
                          (!matrix || value.shape(1) == static_cast<size_t>(own.cols()));
        if (!fits) {
          std::string given = "(";
          for (size_t d = 0; d < value.ndim(); ++d)
            given += (d ? ", " : "") + std::to_string(value.shape(d));
          throw std::invalid_argument(std::string("StepProblem.") + name + ": shape " + given +
                                      "), the problem's is " +
                                      shape(own.rows(), own.cols(), matrix));
        }
        if constexpr (matrix)
          own = Eigen::Map<const RowMatrix>(value.data(), own.rows(), own.cols());
        else
          own = Eigen::Map<const VectorXd>(value.data(), own.rows());
      },
      nb::for_getter(nb::rv_policy::reference_internal), doc);
}

// the method's answer, the problem's sizes checked against those it was built for (Eigen does
// not check them in Release)
const StepResult& solve(Method& method, const Problem& p) {
  if (p.W.rows() != method.nv || p.J.rows() != method.m || p.C.rows() != method.n_in)
    throw std::invalid_argument(method.built_for() + "; the problem has W " +
                                shape(p.W.rows(), p.W.cols(), true) + ", J " +
                                shape(p.J.rows(), p.J.cols(), true) + ", C " +
                                shape(p.C.rows(), p.C.cols(), true));
  return method.solve(p);
}

nb::object rows_of(const Rows* rows) {
  if (!rows) return nb::none();
  return nb::make_tuple(rows->C, rows->l, rows->u);
}

std::optional<VectorXd> vector_or_none(const nb::object& found) {
  if (found.is_none()) return std::nullopt;
  return nb::cast<VectorXd>(found);
}

// (lo, hi) (nv,) for the step from q after qdot_previous, new arrays
nb::tuple bounds_of(BoxLimit& limit, const VectorXd& q, const VectorXd& previous, double dt) {
  VectorXd lo(previous.size()), hi(previous.size());
  limit.bounds(q, previous, dt, lo, hi);
  return nb::make_tuple(lo, hi);
}

// (C (n_rows, nv), l, u (n_rows,)) for the step from the state's q after qdot_previous
nb::tuple rows_of_limit(RowLimit& limit, State& state, const VectorXd& previous, double dt) {
  MatrixXd C(limit.n_rows, previous.size());
  VectorXd l(limit.n_rows), u(limit.n_rows);
  limit.rows(state, previous, dt, C, l, u);
  return nb::make_tuple(C, l, u);
}

constexpr const char* kSizes = "nv joints, m task rows, n_in general inequality rows";

}  // namespace

Exact exact_routes() {
  // each route takes the GIL for its call: the step loop runs without it
  nb::module_ routes = nb::module_::import_("prrr_pin.step.methods.exact");
  Exact exact;
  nb::object box = routes.attr("box_least_squares"), active = routes.attr("active_set_qp"),
             largest = routes.attr("largest_scale"), closest = routes.attr("closest_in_box");
  exact.box_least_squares = [box](const MatrixXd& W, const VectorXd& c, const MatrixXd& J,
                                  const VectorXd& v, const VectorXd& w, const VectorXd& lo,
                                  const VectorXd& hi) {
    nb::gil_scoped_acquire gil;  // called from the loop, which runs without it
    return vector_or_none(box(W, c, J, v, w, lo, hi));
  };
  exact.active_set_qp = [active](const MatrixXd& H, const VectorXd& g, const VectorXd& lo,
                                 const VectorXd& hi, const VectorXd& start, const MatrixXd* A,
                                 const VectorXd* b, const Rows* rows) {
    nb::gil_scoped_acquire gil;  // called from the loop, which runs without it
    nb::object equality = nb::none();
    if (A) equality = nb::make_tuple(*A, *b);
    return vector_or_none(active(H, g, lo, hi, start, equality, rows_of(rows)));
  };
  exact.largest_scale = [largest](const MatrixXd& J, const VectorXd& v, const VectorXd& lo,
                                  const VectorXd& hi, const Rows* rows)
      -> std::optional<std::pair<VectorXd, double>> {
    nb::gil_scoped_acquire gil;  // called from the loop, which runs without it
    nb::object found = largest(J, v, lo, hi, rows_of(rows));
    if (found.is_none()) return std::nullopt;
    return std::make_pair(nb::cast<VectorXd>(found[0]), nb::cast<double>(found[1]));
  };
  exact.closest_in_box = [closest](const MatrixXd& J, const VectorXd& v, const VectorXd& lo,
                                   const VectorXd& hi) {
    nb::gil_scoped_acquire gil;  // called from the loop, which runs without it
    return vector_or_none(closest(J, v, lo, hi));
  };
  return exact;
}

void bind_kinds(nb::module_& m) {
  nb::class_<Task>(m, "Task", "a task the core computes: rows J_e qd = ff - K e")
      .def_ro("n_rows", &Task::n_rows)
      .def_ro("gain", &Task::gain, "(n_rows,) the feedback gain K of each row [1/s]")
      .def_ro("weight", &Task::weight, "the soft methods' weight of its rows");
  nb::class_<TableTask, Task>(m, "TableTask", "a task whose reference is two tables")
      .def("compute", &rows_at, nb::arg("state"), nb::arg("reference"), nb::arg("i"), kCompute);

  nb::class_<Term>(m, "Term", "an objective term the core computes")
      .def("value_at", &Term::value, nb::arg("state"), nb::arg("qdot"),
           "its value at the step's qd, the state at the step (its q after its qdot_previous "
           "for its dt): the energy account's objective");

  nb::class_<PositionLimits>(m, "PositionLimits",
                            "finite position limits: velocity row v_index[i] limits q entry "
                            "q_index[i] to [lower[i], upper[i]]")
      .def("__init__",
           [](PositionLimits* limits, std::vector<int> q_index, std::vector<int> v_index,
              VectorXd lower, VectorXd upper) {
             new (limits) PositionLimits{std::move(q_index), std::move(v_index),
                                         std::move(lower), std::move(upper)};
           },
           nb::arg("q_index"), nb::arg("v_index"), nb::arg("lower"), nb::arg("upper"));
  nb::class_<BoxLimit>(m, "BoxLimit", "a box limit the core computes")
      .def("bounds", &bounds_of, nb::arg("q"), nb::arg("qdot_previous"), nb::arg("dt"),
           "(lo, hi) (nv,) for the step from q after qdot_previous (zero before the first "
           "step) [m/s or rad/s], new arrays");
  nb::class_<RowLimit>(m, "RowLimit", "an inequality limit the core computes")
      .def_ro("n_rows", &RowLimit::n_rows)
      .def("rows", &rows_of_limit, nb::arg("state"), nb::arg("qdot_previous"), nb::arg("dt"),
           "(C (n_rows, nv), l, u (n_rows,)) for the step from the state's q after "
           "qdot_previous, new arrays");

  nb::class_<Problem> problem(
      m, "StepProblem",
      "the problem every method solves at one step, filled in place each step:\n"
      "  min 1/2 qd^T W qd + c^T qd  s.t.  J qd = v (hard methods; the soft ones weigh "
      "1/2 sum_r w_r (J_r qd - v_r)^2 in),\n"
      "  lower <= qd <= upper,  l <= C qd <= u (n_in rows)");
  problem.def(nb::init<int, int, int>(), nb::arg("nv"), nb::arg("m"), nb::arg("n_in") = 0,
              kSizes)
      .def_prop_ro("nv", [](const Problem& p) { return p.W.rows(); })
      .def_prop_ro("m", [](const Problem& p) { return p.J.rows(); })
      .def_prop_ro("n_in", [](const Problem& p) { return p.C.rows(); })
      .def("set_weights", &Problem::set_weights, nb::arg("weights"),
           "the task rows' weights (m,), each > 0")
      .def_prop_ro("weight", [](const Problem& p) { return p.weight; },
                   "the one weight every row shares, None where they differ")
      .def_prop_ro("weights", [](const Problem& p) { return p.weights; },
                   "(m,) the soft methods' weight of each task row (a copy)");
  array<MatrixXd, &Problem::W>(problem, "W", "(nv, nv) quadratic objective, symmetric");
  array<VectorXd, &Problem::c>(problem, "c", "(nv,) linear objective");
  array<MatrixXd, &Problem::J>(problem, "J", "(m, nv) the stacked tasks' Jacobians");
  array<VectorXd, &Problem::v>(problem, "v", "(m,) the stacked tasks' commanded rates");
  array<VectorXd, &Problem::lower>(problem, "lower", "(nv,) velocity box [m/s or rad/s]");
  array<VectorXd, &Problem::upper>(problem, "upper", "(nv,) velocity box [m/s or rad/s]");
  array<MatrixXd, &Problem::C>(problem, "C", "(n_in, nv) general inequalities l <= C qd <= u");
  array<VectorXd, &Problem::l>(problem, "l", "(n_in,)");
  array<VectorXd, &Problem::u>(problem, "u", "(n_in,)");

  nb::class_<StepResult>(m, "StepResult", "a method's answer for one step")
      .def(nb::init<>())
      .def_rw("qdot", &StepResult::qdot, "(nv,) [m/s or rad/s], always finite")
      .def_rw("status", &StepResult::status)
      .def_rw("alpha", &StepResult::alpha, "the share of v applied (below 1 on a SCALED step)")
      .def_rw("iterations", &StepResult::iterations, "the QP solver's iterations (0: none)")
      .def_rw("solver_time", &StepResult::solver_time,
              "wall time in the numerical solver (factorisations, proxsuite) [s]");

  nb::class_<Method>(m, "Method", "a method the core computes")
      .def_ro("nv", &Method::nv)
      .def_ro("m", &Method::m)
      .def_ro("n_in", &Method::n_in)
      .def("solve", &solve, nb::arg("problem"), nb::rv_policy::reference_internal,
           "its answer to the problem (the same StepResult every call: copy what you keep)");
}

}  // namespace prrr
