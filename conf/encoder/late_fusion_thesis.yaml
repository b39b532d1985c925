# Fig. 4.5 at thesis-like width (camera conv32-conv64, lidar conv1d 16): about 4x slower on a CPU.
defaults:
  - late_fusion
  - _self_

name: late_fusion_thesis
camera_channels: [32, 64]
lidar_channels: [16]
