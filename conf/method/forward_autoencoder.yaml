# @package _global_
# SRL baseline (docs/methods.md): the configured encoder trained with a forward model and an autoencoder at equal
# weights, priors=forward_autoencoder: the combination the thesis's future work suggests (6.1).
defaults:
  - override /priors: forward_autoencoder
