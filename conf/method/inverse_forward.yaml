# @package _global_
# SRL baseline (docs/methods.md): the configured encoder trained with an inverse and a forward model at equal
# weights, priors=inverse_forward (SRL Zoo).
defaults:
  - override /priors: inverse_forward
