# @package _global_
# Thesis 5.4 / C.1b: the square with an obstacle between start and target, non-recurrent against recurrent.
#   srl sweep -m +experiment=rq2_obstacle [hydra/launcher=joblib]
hydra:
  sweep:
    dir: ${out_root}/multirun/rq2_obstacle
  sweeper:
    params:
      env: square_obstacle
      method: early_fusion,recurrent
      seed: 0,1,2
