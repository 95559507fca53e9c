# Paper, case 2 (Sec. 5): mass-matrix metric and the potential term, wp = 0.5 (eq. 23, ERRATA sign).
name: "Case 2: kinetic + potential energy (wp = 0.5)"
robot:
  urdf: ../urdf/prrr.urdf
  frame: ee
  task_axes: [x, z]
  q0: [0.0, 0.5, -1.0, 0.8]
ik:
  method: analytic
  K: 0.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.5}
trajectory:
  type: paper_circle
  dt: 0.001
  duration: 6.283185307179586
