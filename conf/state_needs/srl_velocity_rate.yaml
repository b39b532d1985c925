# @package _global_
# conf/state/srl_velocity_rate.yaml reads a train-srl run as state=srl does.
defaults:
  - srl
