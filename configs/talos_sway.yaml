# Talos (example-robot-data), a humanoid on a free-flyer base: its centre of mass sways 4 cm
# to the left and back every 4 s over its two flat feet (held, position and orientation),
# while its left hand follows a 10 cm vertical circle and the base keeps its orientation.
# The centre of mass has a trajectory of its own (the task's trajectory key); the hand
# follows the run's. The circle starts moving at t = 0: the acceleration limit takes the
# jump from rest over the first steps. 21 task and contact rows on 38 velocity rows leave the
# mass metric 17 to choose from.
name: "Talos: centre-of-mass sway on two flat feet, the left hand on a circle"
robot:
  example_robot_data: talos
tasks:
  - type: center_of_mass
    axes: [x, y, z]
    trajectory: {type: sine, amplitude: [0.0, 0.04, 0.0], period: 4.0}
  - {type: frame_orientation, frame: base_link}
  - {type: frame_position, frame: gripper_left_base_link, axes: [x, y, z]}
ik:
  method: drift_qp
  K: 10.0
  wt: 10000.0
objective:
  - {type: kinetic, metric: mass, wk: 1.0}
  - {type: potential, wp: 0.05}
limits:
  - {type: velocity}
  - {type: position}
  - {type: base_velocity, linear: 0.5, angular: 1.0}
  - {type: acceleration, qddot_max: 10.0}
  - {type: contact, frames: [left_sole_link, right_sole_link], orientation: true, K: 100.0}
trajectory:
  type: circle
  radius: 0.1
  omega: 1.5707963267948966
  plane: [y, z]
  dt: 0.002
  duration: 8.0
