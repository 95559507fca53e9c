# Beyond the paper: tracking first, energy second, under the drift-corrected run's bounds
# (the URDF's velocity and position limits) and gain K = 10. Where J qd = v has a solution in
# the box this is the bounded QP's answer; where not, the task velocity closest to v the box
# allows, then the least energy among the joint velocities that give it. No task weight to tune.
name: "Prioritized: tracking first, then energy (K = 10)"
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
trajectory:
  type: paper_circle
  dt: 0.001
  duration: 6.283185307179586
