# @package _global_
# SRL ceiling (docs/methods.md): the configured encoder regressed onto the ground-truth pose, priors=supervised.
# THE ONE METHOD THAT READS THE GROUND TRUTH: an upper bound for the others, not state representation learning.
defaults:
  - override /priors: supervised
