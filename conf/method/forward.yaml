# @package _global_
# SRL baseline (docs/methods.md): the configured encoder trained with a forward model, priors=forward: an MLP
# predicts s_{t+1} from (s_t, a_t) (SRL Zoo).
defaults:
  - override /priors: forward
