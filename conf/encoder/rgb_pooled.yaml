# Fig. 4.6: camera only with max pooling, for 100x100 RGB observations (the gym pixel tasks).
name: rgb_pooled
arch: rgb_pooled
state_dim: 5
camera_channels: [16, 32, 32]
lidar_channels: []
hidden: [64]
output_noise_std: 1.0e-6
