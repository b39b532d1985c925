# @package _global_
# RQ2 (thesis 5.3, fig. 5.22, appendix F) as the thesis built it: in the large square, targets 1 and 2
# (env.target 0 and 1), the late-fusion encoder of fig. 4.5 with set 3 against the same streams feeding
# fig. 4.8's two LSTM layers with set3_recurrent, both at the thesis's widths. Three seeds.
#   srl sweep -m +experiment=rq2_thesis [hydra/launcher=joblib]
# The one-colour L-shape as the thesis ran it (500 episodes):
#   srl sweep -m +experiment=rq2_thesis env=l_shape_one_color env.target=0 rl.episodes=500
hydra:
  sweep:
    dir: ${out_root}/multirun/rq2_thesis
  sweeper:
    params:
      env: large_square
      env.target: 0,1
      method: late_fusion_thesis,recurrent_late_fusion_thesis
      seed: 0,1,2
