# Fig. 4.8 as the thesis built it: the late-fusion encoder's conv streams (each reduced to the state size)
# feed the two LSTM layers; the thesis never moved its recurrent encoder to the early-fusion streams (6.1).
defaults:
  - recurrent
  - _self_

name: recurrent_late_fusion
base: late_fusion
lidar_channels: [8]
