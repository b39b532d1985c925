# @package _global_
# RQ1 (thesis 5.1, 5.2): the four prior sets in the three rooms at thesis scale, 5 encoder seeds x 3 learner
# seeds (each encoder is trained once and read by its three DDPG runs); the multirun's summary is the thesis's
# results table. Two jobs at a time, one torch thread each (joblib), which on a 2-core CPU finishes sooner than
# one job of two threads; the learner seed varies slowest, so the two jobs running at once train two different
# encoders rather than one waiting for the other's.
#   srl sweep -m +experiment=rq1 [seed=0] [env=small_square] [hydra/launcher=slurm ...]
defaults:
  - override /hydra/launcher: joblib
hydra:
  launcher:
    n_jobs: 2
  sweep:
    dir: ${out_root}/multirun/rq1
  sweeper:
    params:
      rl.seed: 0,1,2
      priors: set1,set2,set3,set4
      env: small_square,l_shape,large_square
      seed: 0,1,2,3,4
