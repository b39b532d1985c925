# Fig. 4.7 at the public version's widths: camera conv32-conv64 -> dense 64, lidar conv1d 32 -> dense 64,
# merge -> 64 -> 32 -> 5.
defaults:
  - early_fusion
  - _self_

name: early_fusion_thesis
camera_channels: [32, 64]
