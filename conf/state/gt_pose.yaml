# The ground truth without the target: DDPG sees the robot's pose (x_r, y_r, theta_r) alone. Where a room draws
# its target per episode (the memory room, conf/env/t_maze.yaml), this is the limit of a policy that never
# learns which target is active: from one start it can reach one of them, about half of the episodes. Runs:
# gt-pose-...
defaults:
  - gt
  - _self_
ground_truth: [x_r, y_r, theta_r]
tag: gt-pose
