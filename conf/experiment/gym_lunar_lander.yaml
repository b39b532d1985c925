# @package _global_
# Thesis 5.4.3: Gymnasium's LunarLanderContinuous-v3 from 100 x 100 RGB frames. 25500 frames of OU
# exploration, an encoder trained with prior set 3 on the camera alone (the pooled encoder of fig. 4.6), then
# DDPG on [s_t, s_t - s_{t-1}] of the learned state, beside DDPG on the task's 8-D ground truth. Episodes are
# Gymnasium's (at most 1000 steps); a landing at rest counts as a hit.
#   srl sweep -m +experiment=gym_lunar_lander [hydra/launcher=joblib]
defaults:
  - override /env: lunar_lander
  - override /encoder: rgb_pooled
  - override /priors: set3
rl:
  episodes: 500
hydra:
  sweep:
    dir: ${out_root}/multirun/gym_lunar_lander
  sweeper:
    params:
      state: gt,srl_velocity
      seed: 0,1,2
