# Fig. 4.6 at half the width: camera only, conv 3x3 + batch norm + ReLU + 2x2 max pooling, 8-16-16 channels.
# The thesis draws the pooled encoder without its widths. At 8-16-16 a training step on 100 x 100 frames takes
# about half as long as at rgb_pooled's 16-32-32 (bench/bench_gym.py; docs/benchmarks.md).
defaults:
  - rgb_pooled
  - _self_
name: rgb_pooled_small
camera_channels: [8, 16, 16]
