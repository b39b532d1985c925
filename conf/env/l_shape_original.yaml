# The L-shape as first drawn, before its calibration: two corridors 1.6 m wide (wall centres) and 4.5 m long
# meeting at a right angle, six walls of six colours, start and target on the arms' centre lines, target
# radius 0.25 m. Kept as the example of a room that eq. 4.3 does not solve: DDPG on ground truth learns to
# crash within a few steps rather than search (`srl calibrate env=l_shape_original` names it). The shipped
# RQ1 room is conf/env/l_shape.yaml.
# Calibration: at the end of this file.
name: l_shape_original
description: "L-shape as first drawn (1.6 m x 4.5 m arms), before calibration"
walls:
  - {start: [-0.05, -0.05], end: [-0.05, 4.55], color: [0.80, 0.10, 0.10]}   # west, red
  - {start: [-0.05, 4.55], end: [1.65, 4.55], color: [0.10, 0.65, 0.15]}     # north end, green
  - {start: [1.65, 4.55], end: [1.65, 1.65], color: [0.10, 0.25, 0.85]}      # inner vertical, blue
  - {start: [1.65, 1.65], end: [4.55, 1.65], color: [0.90, 0.80, 0.10]}      # inner horizontal, yellow
  - {start: [4.55, 1.65], end: [4.55, -0.05], color: [0.80, 0.15, 0.75]}     # east end, magenta
  - {start: [4.55, -0.05], end: [-0.05, -0.05], color: [0.10, 0.75, 0.80]}   # south, cyan
start: {x: 0.8, y: 3.7, theta_rad: -1.5707963267948966}
targets:
  - [3.7, 0.8]
reward: {a: 0.2}
action: {v_max_mps: 0.2}
# Calibration (srl calibrate, seeds 0-2, 250 episodes; docs/results/calibration.md): with eq. 4.3 DDPG on ground
# truth learns to crash in all three seeds (0 hits, collisions within about 7 steps). Moving start and target
# 0.4 m off the centre lines alone (env.start.x=0.4 env.targets=[[3.7,0.4]]) still crashes in all three; with
# rl.reward.collision=timeout rl.reward.distance=path it no longer crashes but times out (0 hits). What solved
# it is the shipped l_shape: 2.1 m wide and 3.7 m long arms, target radius 0.4 m, start and target moved off
# the centre lines, all together (ground truth 96, 98, 100, 99, 86 over seeds 0-4; docs/results.md). In this
# geometry a reverse start curriculum over 500 episodes (rl.episodes=500 rl.start_curriculum=300
# rl.reward.distance=path) solves seeds 0 and 1 (100 and 99 hits); seed 2 gets 15.
# A gated curriculum over 2000 episodes (srl calibrate env=l_shape_original name=gated_2000 rl.episodes=2000
# rl.start_curriculum=1000 rl.curriculum_gate=0.8 rl.reward.distance=path, at 4c43580) solves seeds 0 and 2
# (100 hits each); seed 1 gets 18.
