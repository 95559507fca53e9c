// A frame's position on chosen world axes (prrr_pin.FramePosition, paper eq. 2), a PointTask:
//   e = x(q) - x_d on the axes,  J_e = the frame Jacobian's linear rows,  ff = xd_d.
#include <nanobind/stl/vector.h>

#include "../bindings.hpp"

namespace prrr {
namespace {

class FramePosition : public Copyable<FramePosition, PointTask> {
 public:
  FramePosition(int frame, std::vector<int> a, VectorXd gain, double weight)
      : Copyable(std::move(a), std::move(gain), weight), frame_id(frame) {}

  const int frame_id;

 protected:
  const Eigen::Vector3d& point(State& state) override {
    return state.placement(frame_id).translation();
  }
  Eigen::Ref<const MatrixXd> point_jacobian(State& state) override {
    return state.jacobian(frame_id).topRows<3>();
  }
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
