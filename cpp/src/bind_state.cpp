// The kinematic state's Python face: prrr_pin.KinematicState, the one state both loops and the
// parts written in Python read.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>

#include "bindings.hpp"

namespace prrr {

void bind_state(nb::module_& m) {
  nb::class_<SharedModel>(m, "Model", "a robot's model, parsed once, which the core's states "
                                      "share and its pipelines and energy accounts copy")
      .def(
          "__init__",
          [](SharedModel* shared, const std::string& archive) {
            std::shared_ptr<const pinocchio::Model> model;
            {
              nb::gil_scoped_release free;  // the archive's parse: runs in threads go on
              model = std::make_shared<const pinocchio::Model>(load_model(archive));
            }
            new (shared) SharedModel{std::move(model)};
          },
          nb::arg("archive"), "the model of pin.Model.saveToString()")
      .def_prop_ro("nq", [](const SharedModel& s) { return s.model->nq; })
      .def_prop_ro("nv", [](const SharedModel& s) { return s.model->nv; });
  nb::class_<pinocchio::SE3>(m, "Placement", "a frame's pose in the world (Pinocchio's SE3)")
      .def_prop_ro("translation",
                   [](const pinocchio::SE3& M) -> const Eigen::Vector3d& {
                     return M.translation();
                   },
                   nb::rv_policy::reference_internal, "(3,) [m]")
      .def_prop_ro("rotation",
                   [](const pinocchio::SE3& M) -> const Eigen::Matrix3d& { return M.rotation(); },
                   nb::rv_policy::reference_internal, "(3, 3)");
  nb::class_<State>(m, "KinematicState",
                    "A robot's kinematics and dynamics terms at one configuration, updated in "
                    "place: one Pinocchio pass, which every task, objective term and limit of "
                    "the step reads (the compiled loop hands its own to parts written in "
                    "Python). The arrays it returns are new ones: they never alias the core's.")
      .def("__init__",
           [](State* state, nb::handle robot) {
             new (state) State(nb::cast<const SharedModel&>(robot.attr("core_model")).model);
           },
           nb::arg("robot"), "the state of a robot (prrr_pin.Robot), at its neutral q")
      .def(
          "update",
          [](nb::handle self, const VectorXd& q) {
            State& state = nb::cast<State&>(self);
            if (q.size() != state.model.nq)
              throw nb::value_error(("q has " + std::to_string(q.size()) + " entries, the "
                                     "robot " + std::to_string(state.model.nq)).c_str());
            state.update(q);
            return nb::borrow(self);
          },
          nb::arg("q"),
          "move to q: joint placements and Jacobians (forward kinematics included), D(q) by "
          "CRBA, g(q) = dU/dq; returns the state")
      .def(
          "set_step",
          [](nb::handle self, const VectorXd& previous, double dt) {
            State& state = nb::cast<State&>(self);
            if (previous.size() != state.model.nv)
              throw nb::value_error(("qdot_previous has " + std::to_string(previous.size()) +
                                     " entries, the robot " + std::to_string(state.model.nv))
                                        .c_str());
            if (!(dt > 0.0)) throw nb::value_error("dt must be positive");
            state.set_step(previous, dt);
            return nb::borrow(self);
          },
          nb::arg("qdot_previous"), nb::arg("dt"),
          "the step it is at: from q after qdot_previous (nv,), for dt [s] (the loop sets them "
          "each step); returns the state")
      .def_prop_ro("qdot_previous", [](const State& s) -> VectorXd { return s.qdot_previous; },
                   "(nv,) the joint velocity of the step before [rad/s or m/s]")
      .def_prop_ro("dt", [](const State& s) { return s.dt; }, "the step's length [s]")
      .def(
          "nonlinear_effects",
          [](State& state, const VectorXd& v) -> VectorXd { return state.nonlinear_effects(v); },
          nb::arg("v"), "h(q, v) = C(q, v) v + g(q) (nv,) [N m or N] at the last update's q")
      .def_prop_ro("q", [](const State& s) -> VectorXd { return s.q; },
                   "the configuration of the last update")
      .def_prop_ro("D", [](const State& s) -> MatrixXd { return s.D; },
                   "(nv, nv) joint-space inertia [kg, kg m^2]")
      .def_prop_ro("g", [](const State& s) -> VectorXd { return s.g; },
                   "(nv,) generalized gravity dU/dq [N or N m]")
      .def(
          "frame",
          [](State& state, int frame) {
            if (frame < 0 || frame >= state.model.nframes)
              throw nb::index_error("no such frame");
            pinocchio::SE3 pose = state.placement(frame);
            Matrix6x J6 = state.jacobian(frame);
            return nb::make_tuple(nb::cast(std::move(pose)), nb::cast(std::move(J6)));
          },
          nb::arg("frame_id"),
          "(the frame's pose in the world, its (6, nv) Jacobian, linear rows first, in "
          "world-aligned axes at its origin), computed once per update however many parts ask")
      .def(
          "com", [](State& state) -> Eigen::Vector3d { return state.com(); },
          "the centre of mass in the world (3,) [m], computed once per update")
      .def(
          "com_jacobian",
          [](State& state) -> Eigen::Matrix<double, 3, Eigen::Dynamic> {
            return state.com_jacobian();
          },
          "(3, nv) its Jacobian dc/dq in the world, computed once per update")
      .def("__getattr__", [](nb::handle, const std::string& name) -> nb::object {
        throw nb::attribute_error(
            ("the kinematic state has q, D, g, qdot_previous, dt, frame(frame_id), com(), "
             "com_jacobian(), nonlinear_effects(v) and set_step(qdot_previous, dt), not " +
             name + " (Pinocchio's model and data stay in the core)")
                .c_str());
      });
}

}  // namespace prrr
