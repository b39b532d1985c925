# @package _global_
# The ground-truth baseline (thesis 5.1): DDPG on (x_r, y_r, theta_r, x_t, y_t) in the three RQ1 rooms, 15
# seeds each (a ground-truth run has no encoder, so its seed is the learner's: 15 learner runs match an RQ1
# row's 5 encoders x 3 learner seeds). Two jobs at a time, one torch thread each.
#   srl sweep -m +experiment=ground_truth [env=large_square env.target=1]
defaults:
  - override /state: gt
  - override /hydra/launcher: joblib
hydra:
  launcher:
    n_jobs: 2
  sweep:
    dir: ${out_root}/multirun/ground_truth
  sweeper:
    params:
      env: small_square,l_shape,large_square
      seed: range(15)
