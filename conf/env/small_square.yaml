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
start: {x: -0.6, y: -0.6}
targets:
  - [0.6, 0.6]
