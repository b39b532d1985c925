# A room of another shape than the shipped ones (conf/env/), to try a learner setting on: a 6 x 3 m hall cut in
# two by a wall with one 1.45 m door at its north end; the start is in the west room's south-west, the target in
# the east room's south-east, so the way goes up to the door, through it and down again: 4.4 m in a straight
# line, 5.0 m along the shortest collision-free path (srl calibrate prints both).
#   srl calibrate hydra.searchpath=[file://$PWD/docs/rooms] env=two_rooms
name: two_rooms
description: "two rooms joined by one door at the north end of the wall between them"
walls:
  - {start: [-3.05, -1.55], end: [3.05, -1.55], color: [0.80, 0.10, 0.10]}
  - {start: [3.05, -1.55], end: [3.05, 1.55], color: [0.10, 0.65, 0.15]}
  - {start: [3.05, 1.55], end: [-3.05, 1.55], color: [0.10, 0.25, 0.85]}
  - {start: [-3.05, 1.55], end: [-3.05, -1.55], color: [0.90, 0.80, 0.10]}
blocks:
  - {center: [0.0, -0.75], size_m: [0.1, 1.6, 1.0], color: [0.45, 0.30, 0.20]}
start: {x: -2.2, y: -0.8, theta_rad: 0.0}
targets:
  - [2.2, -0.8]
target_radius_m: 0.4
reward: {a: 0.2}
action: {v_max_mps: 0.2}
