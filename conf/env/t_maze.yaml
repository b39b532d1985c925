# A memory room (a T-maze, as Bakker's 2002 recurrent-RL T-maze): a corridor 1.2 m wide and 1.0 m long leads
# north into a crossbar 1.6 m wide whose two arms end 2.4 m to the east and to the west of the corridor's axis.
# Each episode's target is drawn between the ends of the two arms (target_draw: episode), and a cue panel on the
# crossbar's north wall, straight ahead of the start, names it in the colour of that arm's end wall (red east,
# blue west) in the episode's first 2 observations; afterwards it shows the north wall's own white. From then on
# camera and lidar are the same for both targets at the same pose (tests/test_memory_room.py). The wrong arm's
# end ends the episode (wrong_target_ends, reward -r_t), so a policy that cannot recall the cue, and has not
# turned its first two steps' view of it into a different pose, reaches about half of the targets. The
# ground-truth state holds the active target (x_t, y_t).
# The first, larger T-maze (a 2.1 m corridor 2.1 m long, arms ending 3.15 m out, 5 m of path) was not solved by
# DDPG on ground truth: at 7c54bc8 it reached a target once in 447 episodes of seeds 0 and 1 and learned to
# crash, and random exploration from its start almost never turned into an arm. This one has 2.4 m of path,
# about as much as the small square's 1.7 m diagonal plus a turn.
# Calibrated (docs/results/t_maze.md; DDPG on ground truth, seeds 0-4, hits in the last 100 episodes): eq. 4.3
# as it is, 250 episodes: 0, 3, 26, 36, 2 (at 1019193); rl.reward.distance=path: 0, 64, 38, 0, 58; with
# rl.reward.collision=timeout too: 22, 0, 37, 0, 0; path over 500 episodes: 49, 64, 15, 45, 46; over 1000: 56,
# 100, 100, 53, 92; over 2000: 100, 98, 100, 100, 100 (at d1965c1). A seed that stalls near 50 drives into one
# arm whatever the target; with two targets each one gets half the episodes, so the room needs about eight times
# the small square's. Solved with: rl.reward.distance=path rl.episodes=2000 (+experiment=memory_room uses it).
# The same on the pose alone (state=gt_pose, no target in the state), at 94a6a73: 53, 3, 45, 51, 50: about half
# the targets, the limit of a state that forgets the cue (docs/results/memory_room.md).
name: t_maze
description: "T-maze, target drawn per episode, a cue at the start (memory room)"
walls:
  - {start: [-0.6, -0.05], end: [0.6, -0.05], color: [0.10, 0.65, 0.15]}     # south, green
  - {start: [0.6, -0.05], end: [0.6, 0.95], color: [0.90, 0.80, 0.10]}       # corridor east, yellow
  - {start: [0.6, 0.95], end: [2.4, 0.95], color: [0.80, 0.15, 0.75]}        # east arm south, magenta
  - {start: [2.4, 0.95], end: [2.4, 2.55], color: [0.80, 0.10, 0.10]}        # east arm's end, red
  - {start: [2.4, 2.55], end: [-2.4, 2.55], color: [0.95, 0.95, 0.95]}       # north, white
  - {start: [-2.4, 2.55], end: [-2.4, 0.95], color: [0.10, 0.25, 0.85]}      # west arm's end, blue
  - {start: [-2.4, 0.95], end: [-0.6, 0.95], color: [0.10, 0.75, 0.80]}      # west arm south, cyan
  - {start: [-0.6, 0.95], end: [-0.6, -0.05], color: [0.95, 0.50, 0.10]}     # corridor west, orange
cues:
  # on the north wall's face opposite the corridor: red while the east target is active, blue for the west
  - center: [0.0, 2.485]
    size_m: [1.6, 0.02, 1.0]
    colors: [[0.80, 0.10, 0.10], [0.10, 0.25, 0.85]]
    visible_steps: 2
    hidden_color: [0.95, 0.95, 0.95]
start: {y: 0.5, theta_rad: 1.5707963267948966}
targets:
  - [1.85, 1.75]   # east arm's end
  - [-1.85, 1.75]  # west arm's end
target_draw: episode
wrong_target_ends: true
target_radius_m: 0.4
reward: {a: 0.2}
action: {v_max_mps: 0.2}
