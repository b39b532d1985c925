# @package _global_
# Thesis 5.4 / C.1a: the large square with a visual feature on the wall next to target 2 (the room's default
# target); the thesis reached it 80 times in the last 100 with the non-recurrent encoder.
#   srl sweep -m +experiment=rq2_feature [hydra/launcher=joblib]
hydra:
  sweep:
    dir: ${out_root}/multirun/rq2_feature
  sweeper:
    params:
      env: large_square_feature
      method: early_fusion,recurrent
      seed: 0,1,2
