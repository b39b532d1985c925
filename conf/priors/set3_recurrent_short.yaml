# set3_recurrent trained for 10 epochs instead of the thesis's 30 (the same run stopped at epoch 10: there
# is no lr schedule). In an earlier version, on the one-colour L-shape with window context and one encoder
# seed, its policies reached the target more often than the 30-epoch encoder's (not yet regenerated over
# seeds); why, we have not found out.
defaults:
  - set3_recurrent
  - _self_

name: set3_recurrent_short
description: "set3_recurrent, 10 epochs"
epochs: 10
