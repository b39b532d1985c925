# Thesis fig. C.1b. Inner size 4 x 4 m, four colours, a 0.6 m block midway between start and target,
# which face each other across the diagonal: the straight line to the target runs into the obstacle.
# a = 0.3 keeps the reward range like the other rooms' (a x largest distance about 1.7).
name: square_obstacle
description: "square with an obstacle between start and target (thesis C.1b)"
walls:
  - {start: [-2.05, -2.05], end: [2.05, -2.05], color: [0.80, 0.10, 0.10]}
  - {start: [2.05, -2.05], end: [2.05, 2.05], color: [0.10, 0.65, 0.15]}
  - {start: [2.05, 2.05], end: [-2.05, 2.05], color: [0.10, 0.25, 0.85]}
  - {start: [-2.05, 2.05], end: [-2.05, -2.05], color: [0.90, 0.80, 0.10]}
blocks:
  - {center: [0.0, 0.0], size_m: [0.6, 0.6, 0.5], color: [0.45, 0.30, 0.20]}
start: {x: -1.3, y: -1.3, theta_rad: 0.7853981633974483}
targets:
  - [1.3, 1.3]
reward: {a: 0.3}
action: {v_max_mps: 0.2}
