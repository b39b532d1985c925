# @package _global_
# SRL baseline (docs/methods.md): the configured encoder trained with an inverse model, priors=inverse: an MLP
# predicts a_t from (s_t, s_{t+1}) (SRL Zoo).
defaults:
  - override /priors: inverse
