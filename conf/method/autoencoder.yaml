# @package _global_
# SRL baseline (docs/methods.md): the configured encoder (default early_fusion) trained as an autoencoder,
# priors=autoencoder: MSE reconstruction of the camera and lidar from the state (SRL Zoo).
defaults:
  - override /priors: autoencoder
