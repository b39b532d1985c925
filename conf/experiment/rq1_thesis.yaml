# @package _global_
# RQ1 (thesis 5.1, 5.2) on the thesis's own encoder: the late-fusion network of fig. 4.5 at its widths
# (late_fusion_thesis), which the thesis used "in all experiments unless specified otherwise" (4.2.2), where
# +experiment=rq1 uses this tool's default, the early-fusion encoder of fig. 4.7 (the thesis's final
# architecture, 5.5). The four prior sets in the three rooms, three seeds, at thesis scale.
#   srl sweep -m +experiment=rq1_thesis [hydra/launcher=joblib]
defaults:
  - override /encoder: late_fusion_thesis
hydra:
  sweep:
    dir: ${out_root}/multirun/rq1_thesis
  sweeper:
    params:
      priors: set1,set2,set3,set4
      env: small_square,l_shape,large_square
      seed: 0,1,2
