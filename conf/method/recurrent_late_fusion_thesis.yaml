# @package _global_
# The thesis's recurrent encoder (fig. 4.8 on fig. 4.5's streams, its widths) with its recurrent training
# (priors set3_recurrent, 4.2.3).
defaults:
  - override /encoder: recurrent_late_fusion_thesis
  - override /priors: set3_recurrent
