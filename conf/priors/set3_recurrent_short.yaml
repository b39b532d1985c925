# set3_recurrent trained for 10 epochs instead of the thesis's 30 (the same run stopped at epoch 10: there
# is no lr schedule). On the one-colour L-shape, run with window context, its policies reached the target
# more than twice as often as the 30-epoch encoder's (README, RQ2); why, we have not found out.
defaults:
  - set3_recurrent
  - _self_

name: set3_recurrent_short
description: "set3_recurrent, 10 epochs"
epochs: 10
