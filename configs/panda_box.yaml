# panda_circle.yaml's pose circle with a box in its way, a wall in front of the arm and a post
# beside it. The collision limit keeps the hand and fingers 2 cm off the box (they stop short of
# it while the path runs inside it, up to 11 cm from the path), the links 2 cm off the wall and
# the post, and off one another (its SRDF's pairs skipped). Without the limit the fingers go
# 6.4 cm into the box, link 3 10.5 cm through the post, and the hand comes 1.8 cm to the wall.
name: "Panda: pose circle past a box, a wall and a post (collision limit)"
robot:
  example_robot_data: panda
  locked_joints: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}
tasks:
  - {type: frame_position, frame: panda_hand_tcp, axes: [x, y, z]}
  - {type: frame_orientation, frame: panda_hand_tcp}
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
  - {type: collision, influence: 0.10, safety: 0.02, gain: 0.5, self_collision: true,
     obstacles: [{type: box, name: box, size: [0.2, 0.06, 0.06], position: [0.31, 0.14, 0.387]},
                 {type: halfspace, name: wall, normal: [-1, 0, 0], offset: -0.38},
                 {type: cylinder, name: post, radius: 0.04, length: 1.0,
                  position: [0.0, -0.3, 0.5]}]}
trajectory:
  type: circle
  radius: 0.1
  omega: 1.0
  plane: [y, z]
  dt: 0.002
  duration: 6.283185307179586
