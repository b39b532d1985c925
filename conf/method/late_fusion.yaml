# @package _global_
# The late-fusion encoder (fig. 4.5, the thesis's architecture for RQ1 and RQ2) with prior set 3.
defaults:
  - override /encoder: late_fusion
  - override /priors: set3
