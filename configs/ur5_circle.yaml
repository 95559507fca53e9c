# UR5 (example-robot-data): the drift-corrected QP on a 3-D position task, with the mass metric
# and the gravity term; a 15 cm circle in the horizontal plane through the start point.
name: "UR5: drift-corrected QP, 3-D position task"
robot:
  example_robot_data: ur5
  frame: tool0
  task_axes: [x, y, z]
  q0: [0.0, -1.2, 1.6, -1.9, -1.5708, 0.0]
ik:
  method: drift_qp
  K: 10.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.05}
trajectory:
  type: circle
  radius: 0.15
  omega: 1.0
  plane: [x, y]
  dt: 0.002
  duration: 6.283185307179586
