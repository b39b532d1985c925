# @package _global_
# Fig. 4.8 as the thesis built it (the LSTM on the late-fusion streams), trained with priors set3_recurrent.
defaults:
  - override /encoder: recurrent_late_fusion
  - override /priors: set3_recurrent
