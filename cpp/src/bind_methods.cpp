// The methods' Python face: the step problem (prrr_pin.StepProblem), a method's answer
// (prrr_pin.StepResult) and each built-in method bound under its Python name, solvable one
// problem at a time from Python.
#include <string>

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include "bindings.hpp"
#include "methods.hpp"

namespace prrr {

namespace {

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

// the exact routes where proxsuite stops short, the functions of prrr_pin.step.methods.exact (scipy)
Exact exact_routes() {
  nb::module_ routes = nb::module_::import_("prrr_pin.step.methods.exact");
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

constexpr const char* kInsideBox =
    "whether the last step's optimum without the box lay inside it (proxsuite skipped)";
constexpr const char* kSizes = "nv joints, m task rows, n_in general inequality rows";

}  // namespace

void bind_methods(nb::module_& m) {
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
  nb::class_<Analytic, Method>(m, "Analytic", "the closed form (eq. 8-10, ERRATA), no limits")
      .def(nb::init<int, int, double, int>(), nb::arg("nv"), nb::arg("m"),
           nb::arg("singular_tol") = 1e-4, nb::arg("n_in") = 0)
      .def_ro("singular_tol", &Analytic::singular_tol,
              "the smallest eigenvalue of J W^-1 J^T allowed, relative to the largest");
  nb::class_<DriftQP, Method>(m, "DriftQP", "the tasks as weighted least squares in the box "
                                            "(eq. 33-38, ERRATA)")
      .def("__init__",
           [](DriftQP* method, int nv, int m_, int n_in) {
             new (method) DriftQP(nv, m_, n_in, exact_routes());
           },
           nb::arg("nv"), nb::arg("m"), nb::arg("n_in") = 0)
      .def_prop_ro("inside_box", &DriftQP::inside_box, kInsideBox);
  nb::class_<BoundedQP, Method>(m, "BoundedQP", "J qd = v in the box, scaled where the box "
                                                "cannot give v whole (eq. 28-32, ERRATA)")
      .def("__init__",
           [](BoundedQP* method, int nv, int m_, int n_in, const std::string& scaling) {
             if (scaling != "smooth" && scaling != "exact")
               throw std::invalid_argument("scaling must be 'smooth' or 'exact', got '" +
                                           scaling + "'");
             new (method) BoundedQP(nv, m_, n_in, scaling == "smooth", exact_routes());
           },
           nb::arg("nv"), nb::arg("m"), nb::arg("n_in") = 0, nb::arg("scaling") = "smooth")
      .def_prop_ro("scaling",
                   [](const BoundedQP& method) { return method.smooth ? "smooth" : "exact"; })
      .def_prop_ro("inside_box", &BoundedQP::inside_box, kInsideBox);
  nb::class_<Prioritized, Method>(m, "Prioritized", "the task as closely as the box allows, "
                                                    "then the least energy")
      .def("__init__",
           [](Prioritized* method, int nv, int m_, int n_in) {
             new (method) Prioritized(nv, m_, n_in, exact_routes());
           },
           nb::arg("nv"), nb::arg("m"), nb::arg("n_in") = 0);
}

}  // namespace prrr
