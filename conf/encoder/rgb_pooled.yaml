# Fig. 4.6: camera only with max pooling, for 100x100 RGB observations (the gym pixel tasks).
name: rgb_pooled
arch: rgb_pooled
camera_channels: [16, 32, 32]
lidar_channels: []
hidden: [64]
