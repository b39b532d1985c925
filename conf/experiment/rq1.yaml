# @package _global_
# RQ1 (thesis 5.1, 5.2): the four prior sets in the three rooms, three seeds, at thesis scale; the
# multirun's summary is the thesis's results table.  srl sweep -m +experiment=rq1 [hydra/launcher=joblib]
hydra:
  sweep:
    dir: ${out_root}/multirun/rq1
  sweeper:
    params:
      priors: set1,set2,set3,set4
      env: small_square,l_shape,large_square
      seed: 0,1,2
