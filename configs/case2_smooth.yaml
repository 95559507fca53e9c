# Case 2's energy (mass metric, wp = 0.5) without its jump from rest: the prioritized method
# under the URDF's velocity and position limits, with joint accelerations of at most 5 rad/s^2
# (m/s^2 for the carriage) and the gain K = 10 that brings the lag back. Case 2 asks for
# 12.4 rad/s at t = 0 and up to 191 times its effort limits; here the start is 0.005 rad/s.
name: "Case 2, smooth: prioritized, accelerations <= 5 rad/s^2 (K = 10)"
robot:
  urdf: ../urdf/prrr.urdf
  frame: ee
  task_axes: [x, z]
  q0: [0.0, 0.5, -1.0, 0.8]
ik:
  method: prioritized
  K: 10.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.5}
limits:
  - {type: velocity}
  - {type: position, gain: 0.5}
  - {type: acceleration, qddot_max: 5.0}
trajectory:
  type: paper_circle
  dt: 0.001
  duration: 6.283185307179586
