# Panda (example-robot-data) with its fingers locked: the drift-corrected QP on a pose task.
# The hand's centre follows a 10 cm vertical circle while its start orientation is held.
# The two tasks are listed under tasks: (each may have its own K and weight; here both take
# ik.K and ik.wt), the same as robot: {frame: panda_hand_tcp, task_axes: [x, y, z],
# orientation: true}.
name: "Panda: drift-corrected QP, pose task, fingers locked"
robot:
  example_robot_data: panda
  locked_joints: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
tasks:
  - {type: frame_position, frame: panda_hand_tcp, axes: [x, y, z]}
  - {type: frame_orientation, frame: panda_hand_tcp}
ik:
  method: drift_qp
  K: 10.0
  wt: 300.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.05}
trajectory:
  type: circle
  radius: 0.1
  omega: 1.0
  plane: [y, z]
  dt: 0.002
  duration: 6.283185307179586
