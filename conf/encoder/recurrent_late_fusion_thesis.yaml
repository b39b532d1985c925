# Fig. 4.8 on fig. 4.5's streams at late_fusion_thesis's widths (camera conv32-conv64, lidar conv1d 16):
# the thesis's own recurrent encoder, for +experiment=rq2_thesis.
defaults:
  - recurrent_late_fusion
  - _self_

name: recurrent_late_fusion_thesis
camera_channels: [32, 64]
lidar_channels: [16]
