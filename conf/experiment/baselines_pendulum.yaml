# @package _global_
# The SRL baselines (docs/methods.md) on the pendulum from pixels (env=pendulum_pole, thesis 5.4.3), beside the
# robotic priors, on the same data, state dimension, seeds, encoder, epochs and DDPG. Every method trains the
# pooled camera encoder at rgb_pooled_small's widths for 5 epochs, the setting of the priors' pendulum rows in
# docs/results/gym.md (even at those widths an epoch takes about 7.5 min a seed on a two-core CPU), and DDPG
# learns on [s_t, (s_t - s_{t-3}) / 3], the lagged velocity under which set 3's state balanced all five seeds
# (the thesis's one-step difference is as much wiggle as motion near balance): named in the report's variant.
# method=set3 is those set-3 runs. PCA projects the raw frames, so it runs as a second sweep with its encoder
# named (an explicit encoder= beside this experiment's wins over method=pca's):
#   srl sweep -m +experiment=baselines_pendulum [hydra/launcher=joblib]
#   srl sweep -m +experiment=baselines_pendulum method=pca encoder=pca hydra.sweep.dir=<out_root>/multirun/baselines_pendulum_pca
# then srl report sweeps=[<both sweep folders>].
# Cost on a two-core CPU (AVX2, fp32): about 25-30 min per gradient-trained encoder and 5 min per DDPG run, so
# about 15 hours for the 30 jobs (27 encoders); PCA and random train nothing.
defaults:
  - override /env: pendulum_pole
  - override /encoder: rgb_pooled_small
  - override /state: srl_velocity
priors:
  epochs: 5
state:
  velocity_lag: 3
  tag: ${priors.name}-${encoder.name}-velocity-lag${state.velocity_lag}
rl:
  episodes: 150
hydra:
  sweep:
    dir: ${out_root}/multirun/baselines_pendulum
  sweeper:
    params:
      method: set3,autoencoder,vae,inverse,forward,reward,inverse_forward,forward_autoencoder,random,supervised
      seed: 0,1,2
