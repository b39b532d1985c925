# A long-path room: a 4 x 4 m square (inner size) with a wall across three quarters of it, four walls of four
# colours and a brown divider from the west wall to 1.6 m short of the east wall. Start and target face
# each other across the divider, 2.2 m apart in a straight line and about 5 m apart around its end, so the
# greedy heading runs into the divider.
# Calibration: at the end of this file.
name: detour
description: "square with a long wall to drive around (a long detour)"
walls:
  - {start: [-2.05, -2.05], end: [2.05, -2.05], color: [0.80, 0.10, 0.10]}   # south, red
  - {start: [2.05, -2.05], end: [2.05, 2.05], color: [0.10, 0.65, 0.15]}     # east, green
  - {start: [2.05, 2.05], end: [-2.05, 2.05], color: [0.10, 0.25, 0.85]}     # north, blue
  - {start: [-2.05, 2.05], end: [-2.05, -2.05], color: [0.90, 0.80, 0.10]}   # west, yellow
blocks:
  - {center: [-0.8, 0.0], size_m: [2.5, 0.1, 1.0], color: [0.45, 0.30, 0.20]}   # the divider, brown
start: {x: -1.3, y: -1.1}
targets:
  - [-1.3, 1.1]
target_radius_m: 0.4
reward: {a: 0.3}
action: {v_max_mps: 0.2}
# Calibration (srl calibrate, seeds 0-2, 250 episodes; docs/results/calibration.md): with eq. 4.3 DDPG on ground
# truth learns to crash into the divider's near side in seeds 0 and 2 (0 hits; seed 1 "not learned", 0 hits).
# With rl.reward.collision=timeout rl.reward.distance=path it drives round the divider's end but never reaches
# the target (0 hits in each seed). Seed 0 over 500 episodes (the same command with rl.episodes=500) came
# within about 0.2 m of the target circle in episodes 150-300 and still never hit it. A reverse start
# curriculum over 500 episodes (rl.episodes=500 rl.start_curriculum=300 rl.reward.distance=path) finds the
# target from nearer starts but not round the divider from the room's start (0, 12, 0 hits). Single ground-truth
# runs (srl train-rl state=gt env=detour seed=S, seeds 0-2; at b373e50, the sincos runs at f20ebca) with that
# curriculum and one more change each: rl.reward.collision=timeout 0, 6, 0 hits (the policy reaches the
# divider's end and runs into the east wall); state.heading=sincos (the heading continuous where the way back
# west crosses +-pi) 0, 1, 0; both of them with rl.replay_size=50000, seeds 0-1: 3, 0. A gated curriculum
# (srl calibrate env=detour name=gated rl.episodes=500 rl.start_curriculum=300 rl.curriculum_gate=0.8
# rl.reward.distance=path, at 9e8b213) moves the start back only while the policy hits: it reaches level 6 of
# 10 (starts at the divider's end) and stays there, and from the room's start every episode then crashes into
# the divider's near side (0, 0, 0 hits); with rl.reward.collision=timeout as well (name=gated_timeout) 0, 0, 0.
# Over 2000 episodes on the path distance (srl calibrate env=detour name=<name> rl.episodes=2000
# rl.reward.distance=path [rl.start_curriculum=1000 [rl.curriculum_gate=0.8]], at 054e685): alone 0, 0, 0 (the
# crash optimum in every seed); with the reverse curriculum over the first 1000 episodes 88, 97, 0 (seed 2 learns
# to crash into the divider); with the gated curriculum 100, 92, 92: solved in every seed, the first setting
# that reaches the target from the room's start.
