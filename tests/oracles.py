"""Oracles for rigid-body terms that share no code with prrr_pin: the robot's URDF read by
yourdfpy, its links' poses, and the energies and dynamics built from them by central
differences. Pinocchio appears nowhere here."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import yourdfpy
from conftest import PRRR_URDF
from scipy.spatial.transform import Rotation

from prrr_pin.robot import Robot as Model
from prrr_pin.sources.example_robot_data import ExampleRobotData

G0 = 9.81
H = 1e-6  # [rad or m] step of the central differences of the kinematics


@dataclass
class Robot:
    """A model under test and its oracle: the same URDF read by yourdfpy; ``frame`` is the
    frame its tasks use."""

    model: Model
    urdf: yourdfpy.URDF
    locked: dict[str, float]
    frame: str

    @property
    def frame_id(self) -> int:
        return self.model.frame_id(self.frame)

    @property
    def floating(self) -> bool:
        return self.model.nq == self.model.nv + 1

    def cfg(self, q: np.ndarray) -> dict[str, float]:
        """yourdfpy's configuration: the model's joints, and the locked ones at their value (a
        free-flyer base's seven entries aside)."""
        joints = self.model.joint_names[6:] if self.floating else self.model.joint_names
        names = dict(zip(joints, q[7:] if self.floating else q, strict=True)) | self.locked
        return {name: names[name] for name in self.urdf.actuated_joint_names}

    def base_pose(self, q: np.ndarray) -> np.ndarray:
        """(4, 4) the root link's world pose: the identity on a fixed base, else q's position
        and quaternion (x, y, z, w) by scipy."""
        pose = np.eye(4)
        if self.floating:
            pose[:3, :3] = Rotation.from_quat(q[3:7]).as_matrix()
            pose[:3, 3] = q[:3]
        return pose

    def moved(self, q: np.ndarray, delta: np.ndarray) -> np.ndarray:
        """q moved by ``delta`` (nv,) to first order: a free-flyer base by its own frame's
        linear and rotation-vector rows (scipy), the joints by addition; central differences
        of any such retraction are the derivatives along the velocity rows."""
        if not self.floating:
            return q + delta
        out = q.copy()
        R = Rotation.from_quat(q[3:7])
        out[:3] = q[:3] + R.apply(delta[:3])
        out[3:7] = (R * Rotation.from_rotvec(delta[3:6])).as_quat()
        out[7:] = q[7:] + delta[6:]
        return out

    def random_q(self, rng: np.random.Generator) -> np.ndarray:
        lim = self.model.position_limits
        q = self.model.neutral()
        q[lim.q_index] = rng.uniform(np.maximum(lim.lower, -np.pi), np.minimum(lim.upper, np.pi))
        if self.floating:
            q[:3] = rng.uniform(-0.5, 0.5, 3)
            q[3:7] = Rotation.random(random_state=rng).as_quat()
        return q


#: the Panda's fingers, locked as in configs/panda_circle.yaml
PANDA_LOCKED = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}


@cache
def load_robot(name: str) -> Robot:
    """"prrr", "ur5", "panda" (fingers locked), or "solo12" and "talos" (free-flyer bases),
    read once per test session."""
    if name == "prrr":
        model, locked, frame = Model.from_urdf(PRRR_URDF), {}, "ee"
    elif name == "ur5":
        model, locked, frame = ExampleRobotData().load("ur5", {})[0], {}, "tool0"
    elif name == "solo12":
        model, locked, frame = ExampleRobotData().load("solo12", {})[0], {}, "FL_FOOT"
    elif name == "talos":
        model, locked, frame = ExampleRobotData().load("talos", {})[0], {}, "left_sole_link"
    else:
        locked, frame = PANDA_LOCKED, "panda_hand_tcp"
        model = ExampleRobotData().load("panda", locked)[0]
    urdf = yourdfpy.URDF.load(str(model.urdf), load_meshes=False, build_collision_scene_graph=False)
    locked = {k: v for k, v in locked.items() if k in urdf.actuated_joint_names}
    return Robot(model, urdf, locked, frame)


def com_poses(robot: Robot, q: np.ndarray) -> dict[str, np.ndarray]:
    """World pose (4x4) of the centre-of-mass frame of each link with mass, by yourdfpy."""
    urdf = robot.urdf
    urdf.update_cfg(robot.cfg(q))
    base = robot.base_pose(q)
    return {
        name: base @ urdf.get_transform(name, urdf.base_link)
        @ (np.eye(4) if link.inertial.origin is None else link.inertial.origin)
        for name, link in urdf.link_map.items()
        if link.inertial is not None and link.inertial.mass > 0
    }


def frame_pose(robot: Robot, q: np.ndarray, link: str) -> np.ndarray:
    """(4, 4) a link's world pose: the chain of the URDF's joints as yourdfpy reads them,
    each origin times its motion (scipy's rotation about its axis, or a slide along it), from
    the root link down. (yourdfpy's own scene graph keeps a cache that answers a q a hair
    away from the last with the last one's poses, 1e-9 m off.)"""
    cfg = robot.cfg(q)
    parent_joint = {joint.child: joint for joint in robot.urdf.robot.joints}
    pose = np.eye(4)
    while link in parent_joint:
        joint = parent_joint[link]
        motion = np.eye(4)
        value = cfg.get(joint.name, 0.0)
        if joint.mimic is not None:
            value = joint.mimic.multiplier * cfg[joint.mimic.joint] + joint.mimic.offset
        if joint.type in ("revolute", "continuous"):
            motion[:3, :3] = Rotation.from_rotvec(value * np.asarray(joint.axis)).as_matrix()
        elif joint.type == "prismatic":
            motion[:3, 3] = value * np.asarray(joint.axis)
        origin = np.eye(4) if joint.origin is None else joint.origin
        pose = origin @ motion @ pose
        link = joint.parent
    return robot.base_pose(q) @ pose


def center_of_mass(robot: Robot, q: np.ndarray) -> np.ndarray:
    """(3,) the mass-weighted mean of the moving links' centres of mass [m]: every link on a
    free-flyer base."""
    moving = moving_links(robot)
    poses = {name: pose for name, pose in com_poses(robot, q).items()
             if robot.floating or name in moving}
    masses = np.array([robot.urdf.link_map[name].inertial.mass for name in poses])
    return masses @ np.array([pose[:3, 3] for pose in poses.values()]) / masses.sum()


def moving_links(robot: Robot) -> set[str]:
    """The links below a joint of the model, every link on a free-flyer base; the others (the
    base, what is fixed to it) add a constant to U, which Pinocchio's potential energy leaves
    out."""
    if robot.floating:
        return set(robot.urdf.link_map)
    moving: set[str] = set()
    joints = robot.urdf.robot.joints
    grew = True
    while grew:
        grew = False
        for j in joints:
            moves = j.parent in moving or (j.type != "fixed" and j.name not in robot.locked)
            if moves and j.child not in moving:
                moving.add(j.child)
                grew = True
    return moving


def potential_energy(robot: Robot, q: np.ndarray) -> float:
    """U(q) = sum m g0 h_c over the moving links [J]."""
    moving = moving_links(robot)
    return sum(
        robot.urdf.link_map[name].inertial.mass * G0 * pose[2, 3]
        for name, pose in com_poses(robot, q).items()
        if name in moving
    )


def gravity(robot: Robot, q: np.ndarray) -> np.ndarray:
    """g(q) = dU/dq by central differences."""
    return np.array([
        (potential_energy(robot, robot.moved(q, H * e))
         - potential_energy(robot, robot.moved(q, -H * e))) / (2 * H)
        for e in np.eye(robot.model.nv)
    ])


def mass_matrix(robot: Robot, q: np.ndarray) -> np.ndarray:
    """D(q) = sum over links of m Jv^T Jv + Jw^T I Jw, the link Jacobians (centre-of-mass
    velocity, angular velocity in the world) by central differences of the poses."""
    nv = robot.model.nv
    steps = [(com_poses(robot, robot.moved(q, H * e)), com_poses(robot, robot.moved(q, -H * e)))
             for e in np.eye(nv)]
    D = np.zeros((nv, nv))
    for name, pose in com_poses(robot, q).items():
        inertial = robot.urdf.link_map[name].inertial
        Jv, Jw = np.zeros((3, nv)), np.zeros((3, nv))
        for i, (plus, minus) in enumerate(steps):
            Jv[:, i] = (plus[name][:3, 3] - minus[name][:3, 3]) / (2 * H)
            skew = (plus[name][:3, :3] - minus[name][:3, :3]) / (2 * H) @ pose[:3, :3].T
            Jw[:, i] = 0.5 * np.array(
                [skew[2, 1] - skew[1, 2], skew[0, 2] - skew[2, 0], skew[1, 0] - skew[0, 1]]
            )
        I_world = pose[:3, :3] @ inertial.inertia @ pose[:3, :3].T
        D += inertial.mass * Jv.T @ Jv + Jw.T @ I_world @ Jw
    return D


def inverse_dynamics(robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Lagrange's equations: tau = D a + (dD/dt) v - 1/2 d(v^T D v)/dq + g, with
    dD/dq_i by central differences of :func:`mass_matrix` (step 1e-4); on a fixed base (a
    free-flyer base's twist is no coordinate's derivative)."""
    assert not robot.floating
    h = 1e-4
    dD = [
        (mass_matrix(robot, q + h * e) - mass_matrix(robot, q - h * e)) / (2 * h)
        for e in np.eye(robot.model.nv)
    ]
    D_dot = sum(v_i * dD_i for v_i, dD_i in zip(v, dD, strict=True))
    dT_dq = np.array([0.5 * v @ dD_i @ v for dD_i in dD])
    return mass_matrix(robot, q) @ a + D_dot @ v - dT_dq + gravity(robot, q)
