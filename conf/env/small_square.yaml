# Thesis fig. 4.1a. Inner size 2.4 x 2.4 m, four walls of four colours: fully observable from the colours.
# Start and target 1.7 m apart: about 12 steps at v_max = 0.15 m/s and 1 s control period, so the
# terminal reward dominates the episode's return, as the thesis observes (5.1).
name: small_square
description: "small square, four colours (thesis 4.1a)"
walls:
  - {start: [-1.25, -1.25], end: [1.25, -1.25], color: [0.80, 0.10, 0.10]}   # south, red
  - {start: [1.25, -1.25], end: [1.25, 1.25], color: [0.10, 0.65, 0.15]}     # east, green
  - {start: [1.25, 1.25], end: [-1.25, 1.25], color: [0.10, 0.25, 0.85]}     # north, blue
  - {start: [-1.25, 1.25], end: [-1.25, -1.25], color: [0.90, 0.80, 0.10]}   # west, yellow
shading: true
start: {x: -0.6, y: -0.6, theta_rad: 0.0}
targets:
  - [0.6, 0.6]
target: 0
target_radius_m: 0.25
reward: {terminal: 20.0, a: 0.5}
action: {v_max_mps: 0.15, w_max_radps: 0.2}
max_steps: 150
control_dt_s: 1.0
