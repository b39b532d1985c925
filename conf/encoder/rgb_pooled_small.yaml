# Fig. 4.6 at half the width: camera only, conv 3x3 + batch norm + ReLU + 2x2 max pooling, 8-16-16 channels.
# The thesis draws the pooled encoder without its widths; at 16-32-32 (rgb_pooled) one training step of 2 x 256
# frames of 100 x 100 takes about 4 s on two AVX2 cores, at 8-16-16 about 1.6 s (bench: bench/profile_srl.py).
defaults:
  - rgb_pooled
  - _self_
name: rgb_pooled_small
camera_channels: [8, 16, 16]
