# @package _global_
# The robotic priors' own row in a sweep over methods that keeps the experiment's encoder: the configured
# encoder with prior set 3 (method=early_fusion also chooses the early-fusion encoder, which a gym task
# cannot take). It adds nothing else, so its runs are set 3's runs of that encoder.
defaults:
  - override /priors: set3
