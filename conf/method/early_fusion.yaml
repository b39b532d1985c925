# @package _global_
# The default non-recurrent encoder (fig. 4.7) with prior set 3: RQ2's non-recurrent side.
defaults:
  - override /encoder: early_fusion
  - override /priors: set3
