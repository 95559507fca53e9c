# The abstract's "initial to desired point": a straight minimum-jerk move, then a hold.
name: "Point to point: straight line, drift-corrected QP"
robot:
  urdf: ../urdf/prrr.urdf
  frame: ee
  task_axes: [x, z]
  q0: [0.0, 0.5, -1.0, 0.8]
ik:
  method: drift_qp
  K: 10.0
  wt: 300.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.5}
trajectory:
  type: line
  goal: [1.0, -1.2]
  move_time: 4.0
  dt: 0.001
  duration: 5.0
