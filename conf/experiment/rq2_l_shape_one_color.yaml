# @package _global_
# RQ2 (thesis 5.3): the L-shape with one-colour, unshaded walls, 500 RL episodes (the thesis's LSTM still
# improved after 250). Non-recurrent (early fusion, and late fusion: the thesis's "old" architecture that
# reached the target 2 times in the last 100) against the recurrent encoder (thesis: 50), as the thesis
# trained and ran it and as recurrent_window (10 epochs; each state sees the last L observations).
#   srl sweep -m +experiment=rq2_l_shape_one_color [hydra/launcher=joblib]
rl:
  episodes: 500
hydra:
  sweep:
    dir: ${out_root}/multirun/rq2_l_shape_one_color
  sweeper:
    params:
      env: l_shape_one_color
      method: early_fusion,late_fusion,recurrent,recurrent_window
      seed: 0,1,2
