# @package _global_
# Thesis 5.4.3: Gymnasium's Pendulum-v1 from 100 x 100 RGB frames. 18000 frames of OU exploration, an encoder
# trained with prior set 3 on the camera alone (the pooled encoder of fig. 4.6), then DDPG on
# [s_t, s_t - s_{t-1}] of the learned state, beside DDPG on the ground truth (cos theta, sin theta, theta dot).
# Three more rows: the same difference as a rate per second (state=srl_velocity_rate, not the thesis's), and the
# two forms on the exact position (state=gt_position_velocity[_rate]), which tell the formulation from the encoder.
# Episodes are Gymnasium's 200 steps; 150 of them, the noise decaying over all.
# The learned state's one-step difference is as much wiggle as motion near balance (bench/velocity_noise.py); on
# env=pendulum_pole state=srl_velocity, state.velocity_lag=3 (not the thesis's) balanced all five seeds under DDPG
# and under TD3 (docs/results/gym.md).
#   srl sweep -m +experiment=gym_pendulum [hydra/launcher=joblib]
# On a two-core AVX2 CPU one epoch of the encoder takes about 7.5 min a seed even at rgb_pooled_small's widths, so
# docs/results/gym.md ran encoder=rgb_pooled_small priors.epochs=5 (named in the report): 92 min for the six jobs.
defaults:
  - override /env: pendulum
  - override /encoder: rgb_pooled
  - override /priors: set3
rl:
  episodes: 150
hydra:
  sweep:
    dir: ${out_root}/multirun/gym_pendulum
  sweeper:
    params:
      state: gt,gt_position_velocity,gt_position_velocity_rate,srl_velocity,srl_velocity_rate
      seed: 0,1,2
