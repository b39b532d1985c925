# @package _global_
# The recurrent encoder with window context, trained 10 epochs (priors set3_recurrent_short).
defaults:
  - override /encoder: recurrent_window
  - override /priors: set3_recurrent_short
