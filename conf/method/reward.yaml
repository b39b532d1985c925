# @package _global_
# SRL baseline (docs/methods.md): the configured encoder trained with a reward model, priors=reward: an MLP
# predicts r_{t+1} from (s_t, s_{t+1}) (SRL Zoo).
defaults:
  - override /priors: reward
