// A frame's position on chosen world axes (prrr_pin.FramePosition, paper eq. 2):
//   e = x(q) - x_d on the axes,  J_e = the frame Jacobian's linear rows,  ff = xd_d;
// a sample of its reference is x_d (rows) [m] and xd_d [m/s].
#include <nanobind/stl/vector.h>

#include "../bindings.hpp"

namespace prrr {
namespace {

class FramePosition : public Copyable<FramePosition, TableTask> {
 public:
  FramePosition(int frame, std::vector<int> a, VectorXd gain, double weight)
      : Copyable(static_cast<int>(a.size()), std::move(gain), weight), frame_id(frame),
        axes(std::move(a)) {}

  void compute_at(State& state, Row x_des, Row xdot_des, Eigen::Ref<VectorXd> e,
                  Eigen::Ref<MatrixXd> J, Eigen::Ref<VectorXd> ff) override {
    const auto& x = state.placement(frame_id).translation();
    const Matrix6x& J6 = state.jacobian(frame_id);
    for (int r = 0; r < n_rows; ++r) {
      e[r] = x[axes[r]] - x_des[r];
      J.row(r) = J6.row(axes[r]);
      ff[r] = xdot_des[r];
    }
  }

  const int frame_id;
  const std::vector<int> axes;  // indices into x, y, z
};

const Bound python_face([](nb::module_& m) {
  nb::class_<FramePosition, TableTask>(
      m, "FramePosition",
      "a frame's position on world axes ``axes`` (indices into x, y, z): e = x(q) - x_d, "
      "J_e = the frame Jacobian's linear rows, ff = xd_d (paper eq. 2)")
      .def(nb::init<int, std::vector<int>, VectorXd, double>(), nb::arg("frame_id"),
           nb::arg("axes"), nb::arg("gain"), nb::arg("weight"))
      .def_ro("frame_id", &FramePosition::frame_id)
      .def_ro("axes", &FramePosition::axes);
});

}  // namespace
}  // namespace prrr
