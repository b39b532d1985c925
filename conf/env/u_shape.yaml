# A long-path room: a U-shaped corridor, arms 2.1 m wide (wall centres, as the L-shape's) around a 1.0 m inner
# block, eight walls of eight colours. The robot starts near the top of the west arm facing down it; the
# target (radius 0.4 m) sits near the top of the east arm, 3.5 m away in a straight line through the inner
# block and about 5.5 m along the corridor, with two 90-degree turns. Every greedy heading from the start
# meets the inner block.
# Calibration: at the end of this file.
name: u_shape
description: "U-shaped corridor, eight colours (a long path around an inner block)"
walls:
  - {start: [-0.05, -0.05], end: [5.15, -0.05], color: [0.80, 0.10, 0.10]}   # south, red
  - {start: [5.15, -0.05], end: [5.15, 4.15], color: [0.10, 0.65, 0.15]}     # east, green
  - {start: [5.15, 4.15], end: [3.05, 4.15], color: [0.10, 0.25, 0.85]}      # east arm's end, blue
  - {start: [3.05, 4.15], end: [3.05, 2.05], color: [0.90, 0.80, 0.10]}      # inner east, yellow
  - {start: [3.05, 2.05], end: [2.05, 2.05], color: [0.80, 0.15, 0.75]}      # inner south, magenta
  - {start: [2.05, 2.05], end: [2.05, 4.15], color: [0.10, 0.75, 0.80]}      # inner west, cyan
  - {start: [2.05, 4.15], end: [-0.05, 4.15], color: [0.95, 0.50, 0.10]}     # west arm's end, orange
  - {start: [-0.05, 4.15], end: [-0.05, -0.05], color: [0.95, 0.95, 0.95]}   # west, white
start: {x: 0.8, y: 3.5, theta_rad: -1.5707963267948966}
targets:
  - [4.3, 3.5]
target_radius_m: 0.4
reward: {a: 0.2}
action: {v_max_mps: 0.2}
# Calibration (srl calibrate, seeds 0-2, 250 episodes; docs/results/calibration.md): with eq. 4.3 DDPG on ground
# truth learns to crash in all three seeds (0 hits; after 100-200 episodes every episode is a collision within
# about 10 steps). With rl.reward.collision=timeout rl.reward.distance=path the crash optimum is gone but the
# target is never found (timing out, 0 hits in each seed). With a reverse start curriculum over 500 episodes
# (srl calibrate env=u_shape name=curriculum rl.episodes=500 rl.start_curriculum=300 rl.reward.distance=path)
# seeds 0 and 2 solve it (100 hits each) and seed 1 crashes near the start (0 hits): 2 of 3 seeds. Seed 1 with
# that curriculum and rl.reward.collision=timeout, or state.heading=sincos, or both with rl.replay_size=50000
# (srl train-rl state=gt env=u_shape seed=1 ...; at b373e50, the sincos runs at f20ebca): 0 hits each. A gated
# curriculum (srl calibrate env=u_shape name=gated rl.episodes=500 rl.start_curriculum=300
# rl.curriculum_gate=0.8 rl.reward.distance=path, at 9e8b213) solves seed 0 (100 hits) and now seed 1 (84), but
# seed 2 never gets past level 2 of 10 (0 hits); with rl.reward.collision=timeout as well (name=gated_timeout)
# 0, 1, 41. Over 2000 episodes on the path distance (srl calibrate env=u_shape name=<name> rl.episodes=2000
# rl.reward.distance=path [rl.start_curriculum=1000 [rl.curriculum_gate=0.8]], at 054e685): alone 0, 86, 85
# (seed 0 learns to crash); with the reverse curriculum over the first 1000 episodes 100, 94, 60; with the gated
# curriculum 100, 89, 13, and with rl.replay_size=50000 as well (at 4c43580) 94, 91, 0 (seed 2 learns to
# crash). The hits of a learned policy swing between about 50 and 100 per 100 episodes late in
# the run, so no setting yet holds 90 in the last 100 in every seed.
