# set3_recurrent trained for 10 epochs instead of the thesis's 30: on the one-colour L-shape the longer
# training spreads the recurrent states further apart (lower causality loss) and they correlate less with
# the pose (README, RQ2).
defaults:
  - set3_recurrent
  - _self_

name: set3_recurrent_short
description: "set3_recurrent, 10 epochs"
epochs: 10
