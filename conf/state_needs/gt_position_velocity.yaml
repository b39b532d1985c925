# @package _global_
# The ground truth in part (conf/state/gt_position_velocity.yaml) reads no encoder either.
defaults:
  - gt
