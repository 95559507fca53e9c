// Contacts (prrr_pin.ContactLimit): frames held where they are, as hard rows of the step,
//   J_i qd = -K e_i   (l = u),
// e_i the frame's drift from its held pose: position x(q) - x_0 [m] on the world axes (J_i the
// frame Jacobian's linear rows) and, for a flat contact, log3(R_0^T R) [rad] (J_i =
// Jlog3 R^T J_w, as the orientation task's).
#include <nanobind/stl/vector.h>

#include "../bindings.hpp"

namespace prrr {
namespace {

class ContactLimit : public Copyable<ContactLimit, RowLimit> {
 public:
  ContactLimit(std::vector<int> frames, RowMatrix positions, RowMatrix rotations, bool flat,
               double gain)
      : Copyable(static_cast<int>(frames.size()) * (flat ? 6 : 3)), frame_ids(std::move(frames)),
        held_positions(std::move(positions)), held_rotations(std::move(rotations)),
        orientation(flat), gain(gain) {}

  void rows(State& state, const VectorXd&, double, Eigen::Ref<MatrixXd> C,
            Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) override {
    const int per = orientation ? 6 : 3;
    for (size_t i = 0; i < frame_ids.size(); ++i) {
      const int at = static_cast<int>(i) * per, frame = frame_ids[i];
      C.middleRows<3>(at) = state.jacobian(frame).topRows<3>();
      l.segment<3>(at) = -gain * (state.placement(frame).translation() -
                                  held_positions.row(i).transpose());
      if (orientation) {
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R0(
            held_rotations.row(i).data());
        orientation_rows(state, frame, R0, l.segment<3>(at + 3), C.middleRows<3>(at + 3));
        l.segment<3>(at + 3) *= -gain;
      }
    }
    u = l;
  }

  const std::vector<int> frame_ids;
  const RowMatrix held_positions, held_rotations;  // (n, 3) [m], (n, 9) row-major
  const bool orientation;
  const double gain;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<ContactLimit, RowLimit>(
      m, "ContactLimit",
      "frames held where they are: J_i qd = -K e_i, e_i a frame's drift from its held pose, "
      "its position and, with ``orientation``, its orientation (log3(R_0^T R))")
      .def(nb::init<std::vector<int>, RowMatrix, RowMatrix, bool, double>(),
           nb::arg("frame_ids"), nb::arg("positions"), nb::arg("rotations"),
           nb::arg("orientation"), nb::arg("gain"))
      .def_ro("frame_ids", &ContactLimit::frame_ids)
      .def_ro("held_positions", &ContactLimit::held_positions, "(frames, 3) [m]")
      .def_ro("held_rotations", &ContactLimit::held_rotations, "(frames, 9) row by row")
      .def_ro("orientation", &ContactLimit::orientation)
      .def_ro("gain", &ContactLimit::gain, "K [1/s]");
});

}  // namespace
}  // namespace prrr
