# @package _global_
# srl train-srl size=quick
priors:
  epochs: 10
