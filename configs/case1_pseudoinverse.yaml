# Paper, case 1 (Sec. 4): D = I, U = 0, so the closed form is the pseudo-inverse (eq. 13).
name: "Case 1: pseudo-inverse (D = I, wp = 0)"
robot:
  urdf: ../urdf/prrr.urdf
  frame: ee
  task_axes: [x, z]
  q0: [0.0, 0.5, -1.0, 0.8]
ik:
  method: analytic
  K: 0.0
objective:
  - {type: kinetic, metric: identity, wk: 1.0}
trajectory:
  type: paper_circle
  dt: 0.001
  duration: 6.283185307179586
