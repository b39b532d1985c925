# @package _global_
# SRL floor (docs/methods.md): the configured encoder at its random initialisation from the seed, never trained
# (priors=random).
defaults:
  - override /priors: random
