# The Panda's hand driven along a straight line to a point beside its own base, its position
# only: the collision limit (self-collision, the SRDF's pairs skipped) keeps the arm's links
# 2 cm apart and uses the arm's four spare degrees of freedom to do it, the hand on its line
# throughout. Without the limit link 5 goes 12 cm into link 0's hull.
name: "Panda: hand to its own base (self-collision limit)"
robot:
  example_robot_data: panda
  locked_joints: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
tasks:
  - {type: frame_position, frame: panda_hand_tcp, axes: [x, y, z]}
ik:
  method: drift_qp
  K: 10.0
  wt: 300.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.05}
limits:
  - {type: velocity}
  - {type: position}
  - {type: collision, influence: 0.10, safety: 0.02, gain: 0.5, self_collision: true}
trajectory:
  type: line
  goal: [0.15, 0.0, 0.25]
  move_time: 3.0
  dt: 0.002
  duration: 4.0
