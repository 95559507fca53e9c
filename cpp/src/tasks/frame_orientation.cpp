// A frame's orientation (prrr_pin.FrameOrientation):
//   e = log3(R_d^T R),  J_e = Jlog3(R_d^T R) R^T J_w,  ff = Jlog3(R_d^T R) R^T R_d w_d;
// a sample of its reference is R_d (9, row-major) and w_d (3) [rad/s] in R_d's axes.
#include "../bindings.hpp"

namespace prrr {
namespace {

class FrameOrientation : public Copyable<FrameOrientation, TableTask> {
 public:
  FrameOrientation(int frame, VectorXd gain, double weight)
      : Copyable(3, std::move(gain), weight), frame_id(frame) {}

  void compute_at(State& state, Row R_row, Row w_row, Eigen::Ref<VectorXd> e,
                  Eigen::Ref<MatrixXd> J, Eigen::Ref<VectorXd> ff) override {
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_des(R_row.data());
    const Eigen::Vector3d w_des = w_row.transpose();
    const Eigen::Matrix3d Jlog = orientation_rows(state, frame_id, R_des, e, J);
    const Eigen::Matrix3d R_err = R_des.transpose() * state.placement(frame_id).rotation();
    ff.noalias() = Jlog * (R_err.transpose() * w_des);
  }

  const int frame_id;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<FrameOrientation, TableTask>(
      m, "FrameOrientation",
      "a frame's orientation: e = log3(R_d^T R), J_e = Jlog3(R_d^T R) R^T J_w, ff = "
      "Jlog3(R_d^T R) R^T R_d w_d; a sample is R_d (3, 3) and w_d (3,) [rad/s] in R_d's axes")
      .def(nb::init<int, VectorXd, double>(), nb::arg("frame_id"), nb::arg("gain"),
           nb::arg("weight"))
      .def_ro("frame_id", &FrameOrientation::frame_id);
});

}  // namespace
}  // namespace prrr
