# Thesis fig. 4.2. Inner size 6 x 6 m, four colours. From 1 m off a wall the 62.2-degree camera sees
# about 1.2 m of it, so near a wall (away from the corners) only one wall is in view; and the lidar
# (3.5 m) sees no wall at all from the middle. Target 1 near a corner (RQ1), target 2 near the middle
# of the north wall (RQ2). v_max is raised to 0.25 m/s for the larger distances (4.1.1).
# Calibrated with DDPG on ground truth: target 1 first sat at (2.2, 2.2), 0.8 m from the walls;
# seed 1 then hit it in only 82 of the last 100 episodes, overshooting past it into the north wall. At
# (2.0, 2.0) seeds 0, 1, 2 hit it in 100, 92 and 99 of the last 100.
name: large_square
description: "large square, four colours (thesis 4.2)"
walls:
  - {start: [-3.05, -3.05], end: [3.05, -3.05], color: [0.80, 0.10, 0.10]}   # south, red
  - {start: [3.05, -3.05], end: [3.05, 3.05], color: [0.10, 0.65, 0.15]}     # east, green
  - {start: [3.05, 3.05], end: [-3.05, 3.05], color: [0.10, 0.25, 0.85]}     # north, blue
  - {start: [-3.05, 3.05], end: [-3.05, -3.05], color: [0.90, 0.80, 0.10]}   # west, yellow
start: {x: -2.0, y: -2.0}
targets:
  - [2.0, 2.0]   # target 1, near the north-east corner
  - [0.0, 2.4]   # target 2, near the middle of the north wall
target_radius_m: 0.3
reward: {terminal: 50.0, a: 0.18}
action: {v_max_mps: 0.25}
