# Paper, case 2 with wp = 0: the document reports abnormal motion, the links folding onto each other.
name: "Case 2 without the potential term (wp = 0): the paper's abnormal run"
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
trajectory:
  type: paper_circle
  dt: 0.001
  duration: 6.283185307179586
