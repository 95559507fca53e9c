// The tasks' Python face: each built-in task bound under its Python name, its rows callable
// from Python at one sample of its reference (the tests and your own code call them).
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/vector.h>

#include "bindings.hpp"

namespace prrr {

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

}  // namespace

void bind_tasks(nb::module_& m) {
  nb::class_<Task>(m, "Task", "a task the core computes: rows J_e qd = ff - K e")
      .def_ro("n_rows", &Task::n_rows)
      .def_ro("gain", &Task::gain, "(n_rows,) the feedback gain K of each row [1/s]")
      .def_ro("weight", &Task::weight, "the soft methods' weight of its rows");
  nb::class_<TableTask, Task>(m, "TableTask", "a task whose reference is two tables");
  nb::class_<FramePosition, TableTask>(
      m, "FramePosition",
      "a frame's position on world axes ``axes`` (indices into x, y, z): e = x(q) - x_d, "
      "J_e = the frame Jacobian's linear rows, ff = xd_d (paper eq. 2)")
      .def(nb::init<int, std::vector<int>, VectorXd, double>(), nb::arg("frame_id"),
           nb::arg("axes"), nb::arg("gain"), nb::arg("weight"))
      .def_ro("frame_id", &FramePosition::frame_id)
      .def_ro("axes", &FramePosition::axes)
      .def("compute", &rows_at, nb::arg("state"), nb::arg("reference"), nb::arg("i"), kCompute);
  nb::class_<FrameOrientation, TableTask>(
      m, "FrameOrientation",
      "a frame's orientation: e = log3(R_d^T R), J_e = Jlog3(R_d^T R) R^T J_w, ff = "
      "Jlog3(R_d^T R) R^T R_d w_d; a sample is R_d (3, 3) and w_d (3,) [rad/s] in R_d's axes")
      .def(nb::init<int, VectorXd, double>(), nb::arg("frame_id"), nb::arg("gain"),
           nb::arg("weight"))
      .def_ro("frame_id", &FrameOrientation::frame_id)
      .def("compute", &rows_at, nb::arg("state"), nb::arg("reference"), nb::arg("i"), kCompute);
}

}  // namespace prrr
