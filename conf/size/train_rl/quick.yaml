# @package _global_
# srl train-rl size=quick: on a size=quick encoder (state=srl) of 10 epochs; DDPG keeps its 250 episodes
priors:
  epochs: 10
