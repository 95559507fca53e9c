# Paper, Sec. 6: the energy problem with joint-velocity bounds (eq. 24-32, ERRATA), open loop.
# The bounds are the URDF's (0.5 m/s, 1 rad/s): on parts of the circle no joint velocity in
# the box meets the command, the step is scaled down, and the arm lags and drifts off the path.
name: "Bounded QP, open loop"
robot:
  urdf: ../urdf/prrr.urdf
  frame: ee
  task_axes: [x, z]
  q0: [0.0, 0.5, -1.0, 0.8]
ik:
  method: qp
  K: 0.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.5}
trajectory:
  type: paper_circle
  dt: 0.001
  duration: 6.283185307179586
