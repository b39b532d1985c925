# @package _global_
# RQ2 (thesis 5.3): the large square with one-colour symmetric walls and three coloured blocks. The room sets
# the recurrent training length to 16 (the thesis needed 16 to separate the states; no policy was learned).
#   srl sweep -m +experiment=rq2_cones [hydra/launcher=joblib]
hydra:
  sweep:
    dir: ${out_root}/multirun/rq2_cones
  sweeper:
    params:
      env: large_square_cones
      method: early_fusion,recurrent
      seed: 0,1,2
