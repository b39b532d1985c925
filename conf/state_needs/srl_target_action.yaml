# @package _global_
# conf/state/srl_target_action.yaml reads a train-srl run as state=srl does.
defaults:
  - srl
