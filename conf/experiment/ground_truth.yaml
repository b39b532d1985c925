# @package _global_
# The ground-truth baseline (thesis 5.1): DDPG on (x_r, y_r, theta_r, x_t, y_t) in the three RQ1 rooms,
# three seeds.  srl sweep -m +experiment=ground_truth
defaults:
  - override /state: gt
hydra:
  sweep:
    dir: ${out_root}/multirun/ground_truth
  sweeper:
    params:
      env: small_square,l_shape,large_square
      seed: 0,1,2
