# Beyond the paper: the drift-corrected step planning ahead (method preview) over three
# stages of 0.2 s of the known circle, with the motors' Joule losses in the objective (README:
# "How far from optimal"). It lags 0.113 m at worst, against drift_corrected's 0.166, at 1.17 s
# of Joule losses against 1.71 (the least-energy motion: 8 mm at 0.757 s).
name: "Preview: drift-corrected over 3 stages of 0.2 s, with the losses term"
robot:
  urdf: ../urdf/prrr.urdf
  frame: ee
  task_axes: [x, z]
  q0: [0.0, 0.5, -1.0, 0.8]
ik:
  method: preview
  stages: 3
  stride: 200
  K: 5.0
  wt: 300.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.5}
  - {type: losses, wl: 1.0}
trajectory:
  type: paper_circle
  dt: 0.001
  duration: 6.283185307179586
