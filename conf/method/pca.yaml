# @package _global_
# SRL baseline: PCA of the raw observations (encoder=pca, fitted by priors=pca; SRL Zoo's baselines/pca.py).
defaults:
  - override /encoder: pca
  - override /priors: pca
