# Paper, Sec. 7: drift correction, v = xd_d + K e as a weighted least-squares task under the
# same bounds (eq. 33-38, ERRATA). It lags where the box cannot follow, then converges back.
name: "Drift-corrected QP (K = 10, wt = 300)"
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
  type: paper_circle
  dt: 0.001
  duration: 6.283185307179586
