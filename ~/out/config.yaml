ik:
  K: 0.0
  method: analytic
  metric: identity
  wk: 1.0
  wp: 0.0
name: 'Case 1: pseudo-inverse (D = I, wp = 0)'
robot:
  frame: ee
  q0:
  - 0.0
  - 0.5
  - -1.0
  - 0.8
  task_axes:
  - x
  - z
  urdf: ~/robots/prrr.urdf
trajectory:
  dt: 0.001
  duration: 0.3
  type: paper_circle
