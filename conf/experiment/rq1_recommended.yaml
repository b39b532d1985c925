# @package _global_
# RQ1's sets 3 and 4 under the recommended learner (conf/rl/recommended.yaml: SAC, eq. 4.3 on the path distance,
# a collision charged as the time-out, the gated start curriculum, 500 episodes) in the three RQ1 rooms, 5
# encoder seeds x 3 learner seeds: beside +experiment=rq1's rows under the thesis's DDPG, it tells what the
# state decides from what the learner's luck decides. Not the thesis's method. Its ground-truth rows:
# srl sweep -m +experiment=ground_truth rl=recommended. Two jobs at a time, one torch thread each.
#   srl sweep -m +experiment=rq1_recommended [seed=0] [env=small_square]
defaults:
  - override /rl: recommended
  - override /hydra/launcher: joblib
hydra:
  launcher:
    n_jobs: 2
  sweep:
    dir: ${out_root}/multirun/rq1_recommended
  sweeper:
    params:
      rl.seed: 0,1,2
      priors: set3,set4
      env: small_square,l_shape,large_square
      seed: 0,1,2,3,4
