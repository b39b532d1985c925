# @package _global_
# The ground truth in part (conf/state/gt_pose.yaml) reads no encoder either.
defaults:
  - gt
