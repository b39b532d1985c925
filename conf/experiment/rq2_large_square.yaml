# @package _global_
# RQ2 (thesis 5.3): the large square, targets 1 and 2 (env.target 0 and 1), the non-recurrent set-3 encoder
# against the recurrent one (set3_recurrent, L = 8). The multirun ends with the summary and, per target,
# `srl compare` of the two: outputs/large_square/compare/rq2_large_square-target<t>-seed<n>/.
#   srl sweep -m +experiment=rq2_large_square [hydra/launcher=joblib]
hydra:
  sweep:
    dir: ${out_root}/multirun/rq2_large_square
  sweeper:
    params:
      env: large_square
      env.target: 0,1
      method: early_fusion,recurrent
      seed: 0,1,2
