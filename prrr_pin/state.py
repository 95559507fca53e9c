"""The kinematic state of one step: one Pinocchio pass at q, which every task and objective
term of the step reads.

    update(q):  joint placements and Jacobians (forward kinematics included),
                D(q) by CRBA (symmetric positive definite), g(q) = dU/dq

Frames are placed on demand (:meth:`KinematicState.frame`), once per update, from the joint
placements of this pass.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .robot import Robot

_LOCAL_WORLD_ALIGNED = pin.LOCAL_WORLD_ALIGNED


class KinematicState:
    """A robot's kinematics and dynamics terms at one configuration, updated in place."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.q = pin.neutral(robot.model)  #: the configuration of the last update
        self.D = np.zeros((robot.nv, robot.nv))  #: (nv, nv) joint-space inertia [kg, kg m^2]
        self.g = np.zeros(robot.nv)  #: (nv,) generalized gravity dU/dq [N or N m]
        self._frames: dict[int, tuple[pin.SE3, np.ndarray]] = {}

    def update(self, q: np.ndarray) -> KinematicState:
        """Move to q: joint Jacobians, D(q), g(q). D and g are new arrays each update (they
        never alias Pinocchio's data)."""
        model, data = self.model, self.data
        self.q = q
        self._frames.clear()
        pin.computeJointJacobians(model, data, q)  # also runs forward kinematics
        self.D = pin.crba(model, data, q)  # pin >= 3 fills the whole symmetric matrix
        self.g = pin.computeGeneralizedGravity(model, data, q)
        return self

    def frame(self, frame_id: int) -> tuple[pin.SE3, np.ndarray]:
        """The frame's pose in the world at q, and its (6, nv) velocity Jacobian, linear rows
        first, in world-aligned axes at the frame's origin. Computed once per update however
        many tasks ask; the pose is Pinocchio's own object (copy what you keep)."""
        found = self._frames.get(frame_id)
        if found is None:
            placement = pin.updateFramePlacement(self.model, self.data, frame_id)
            J6 = pin.getFrameJacobian(self.model, self.data, frame_id, _LOCAL_WORLD_ALIGNED)
            found = self._frames[frame_id] = (placement, J6)
        return found
