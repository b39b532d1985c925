# @package _global_
# conf/state/srl_velocity.yaml reads a train-srl run as state=srl does.
defaults:
  - srl
