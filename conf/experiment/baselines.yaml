# @package _global_
# The standard SRL baselines beside the robotic priors (docs/methods.md), on the same data, state
# dimension, seeds, epochs, metrics and DDPG (state=srl) as RQ1: every method of conf/method/ that trains another
# objective, plus prior set 3 (method=early_fusion: the default encoder with set 3, RQ1's own set-3 runs), in
# RQ1's three rooms with three seeds. The multirun's summary puts them side by side; supervised reads the
# ground truth (the ceiling), random is never trained (the floor).
#   srl sweep -m +experiment=baselines [hydra/launcher=joblib]
hydra:
  sweep:
    dir: ${out_root}/multirun/baselines
  sweeper:
    params:
      method: early_fusion,autoencoder,vae,inverse,forward,reward,inverse_forward,forward_autoencoder,pca,random,supervised
      env: small_square,l_shape,large_square
      seed: 0,1,2
