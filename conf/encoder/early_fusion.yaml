# Fig. 4.7 (5.5): the streams fuse at width 2 x 64, two non-linear layers (64, 32), then linear to the
# state; 32 lidar filters. Camera widths chosen for CPU speed; early_fusion_thesis has the public widths.
# The default encoder: the thesis's final architecture (5.5), and on the small square with set 3 the one
# whose state correlates with x and y (|r| 0.74 / 0.83 against 0.65 / 0.65 for late_fusion, seed 0).
name: early_fusion
arch: early_fusion
lidar_channels: [32]
hidden: [64, 32]
