# @package _global_
# The thesis's encoder for RQ1 and RQ2 (fig. 4.5, used "in all experiments unless specified otherwise")
# at its widths, with prior set 3.
defaults:
  - override /encoder: late_fusion_thesis
  - override /priors: set3
