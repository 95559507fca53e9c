# The drift-corrected run of the paper's circle over a floor at z = -1.4 m that its links go
# 0.25 m through without the collision limit (drift_corrected.yaml is that run): the limit's
# velocity-damper rows keep the three bars 2 cm above it (its safety distance), and the hand
# leaves the circle where it dips under the floor, rejoining it on the way up.
name: "Paper circle over a floor (collision limit)"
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
limits:
  - {type: velocity}
  - {type: position}
  - {type: collision, influence: 0.10, safety: 0.02, gain: 0.5,
     obstacles: [{type: halfspace, normal: [0, 0, 1], offset: -1.4, name: floor}]}
trajectory:
  type: paper_circle
  dt: 0.001
  duration: 6.283185307179586
