# Thesis fig. 4.1b. Two corridors 2.1 m wide (wall centres) and 3.7 m long meeting at a right angle, six
# walls of six colours. The robot starts near the end of one arm facing down it; the target (radius 0.4 m)
# sits near the end of the other arm, about 4 m and one 90-degree turn away, so random OU exploration from
# the start rarely reaches it (the under-explored region the thesis describes). The straight line from
# start to target passes 0.35 m from the inner corner.
# Calibrated with DDPG on ground truth: the first version (1.6 m x 4.5 m arms, target radius
# 0.25 m, start and target on the arms' centre lines) gave 0 hits in the last 100 of 250 episodes: the
# policy learned to crash within ~7 steps (about -26) rather than time out (about -180) and never found
# the target. Shorter arms, then wider ones, then a 0.4 m target radius still gave 0 (seed 0); moving
# start and target 0.4 m off the centre lines, so the greedy heading clears the inner corner, solved it.
name: l_shape
description: "L-shape, six colours (thesis 4.1b)"
walls:
  - {start: [-0.05, -0.05], end: [-0.05, 3.65], color: [0.80, 0.10, 0.10]}   # west, red
  - {start: [-0.05, 3.65], end: [2.05, 3.65], color: [0.10, 0.65, 0.15]}     # north end, green
  - {start: [2.05, 3.65], end: [2.05, 2.05], color: [0.10, 0.25, 0.85]}      # inner vertical, blue
  - {start: [2.05, 2.05], end: [3.65, 2.05], color: [0.90, 0.80, 0.10]}      # inner horizontal, yellow
  - {start: [3.65, 2.05], end: [3.65, -0.05], color: [0.80, 0.15, 0.75]}     # east end, magenta
  - {start: [3.65, -0.05], end: [-0.05, -0.05], color: [0.10, 0.75, 0.80]}   # south, cyan
start: {x: 0.6, y: 3.0, theta_rad: -1.5707963267948966}
targets:
  - [3.0, 0.6]
target_radius_m: 0.4
reward: {a: 0.2}
action: {v_max_mps: 0.2}
