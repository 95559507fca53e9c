# Solo12 (example-robot-data), a quadruped on a free-flyer base: its centre of mass squats
# 5 cm down and back up every 2 s while its four feet stay where they stand (a contact
# limit: hard rows J_foot qd = -K e, e the foot's drift) and its base keeps its orientation.
# The mass metric is the kinetic energy of the whole body, base included; the potential term
# wp g^T qd = wp m g0 dz_com/dt rewards the centre of mass for falling, so the task rows
# (weight wt) hold it up by a little less than they would without it.
name: "Solo12: centre-of-mass squat on four held feet"
robot:
  example_robot_data: solo12
tasks:
  - {type: center_of_mass, axes: [x, y, z]}
  - {type: frame_orientation, frame: base_link}
ik:
  method: drift_qp
  K: 10.0
  wt: 300.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.05}
limits:
  - {type: velocity}
  - {type: position}
  - {type: base_velocity, linear: 0.5, angular: 1.0}
  - {type: contact, frames: [FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT], K: 100.0}
trajectory:
  type: sine
  amplitude: [0.0, 0.0, -0.05]
  period: 2.0
  dt: 0.001
  duration: 4.0
