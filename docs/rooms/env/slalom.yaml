# A room of another shape than the shipped ones (conf/env/), to try a learner setting on: a 6 x 3.6 m hall with
# two 2.5 m baffles from opposite walls at x = -1 and x = 1, so the way from start to target is a slalom (up
# through the top gap, down through the bottom one): 4.8 m in a straight line, 7.5 m along
# the shortest collision-free path (srl calibrate prints both).
#   srl calibrate hydra.searchpath=[file://$PWD/docs/rooms] env=slalom
name: slalom
description: "hall with two baffles from opposite walls (a slalom)"
walls:
  - {start: [-3.05, -1.85], end: [3.05, -1.85], color: [0.80, 0.10, 0.10]}
  - {start: [3.05, -1.85], end: [3.05, 1.85], color: [0.10, 0.65, 0.15]}
  - {start: [3.05, 1.85], end: [-3.05, 1.85], color: [0.10, 0.25, 0.85]}
  - {start: [-3.05, 1.85], end: [-3.05, -1.85], color: [0.90, 0.80, 0.10]}
blocks:
  - {center: [-1.0, -0.6], size_m: [0.1, 2.5, 1.0], color: [0.45, 0.30, 0.20]}
  - {center: [1.0, 0.6], size_m: [0.1, 2.5, 1.0], color: [0.20, 0.45, 0.30]}
start: {x: -2.2, y: -1.0, theta_rad: 1.5707963267948966}
targets:
  - [2.2, 1.0]
target_radius_m: 0.4
reward: {a: 0.3}
action: {v_max_mps: 0.2}
