# Fig. 4.7 (5.5): the streams fuse at width 2 x 64, two non-linear layers (64, 32), then linear to the
# state; 32 lidar filters. Camera widths chosen for CPU speed; early_fusion_thesis has the public widths.
name: early_fusion
arch: early_fusion
state_dim: 5
camera_channels: [8, 16]
lidar_channels: [32]
stream_width: 64
hidden: [64, 32]
output_noise_std: 1.0e-6
