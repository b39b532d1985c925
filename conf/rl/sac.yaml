# Soft Actor-Critic with automatic entropy tuning (Haarnoja et al. 2018, "Soft Actor-Critic Algorithms and
# Applications"): the paper's defaults (table 1): two hidden layers of 256, Adam at 3e-4 for the actor, the
# critics and the temperature, batch 256, replay 1e6, tau 0.005 (rho 0.995), gamma 0.99, target entropy
# -dim(A) on actions normalised to [-1, 1] (the paper's action space), alpha from 1. One update per environment
# step, taken at the end of each episode as the thesis's DDPG takes them. Not the thesis's method: `rl=sac`.
defaults:
  - ddpg
  - _self_

name: sac
algorithm: sac
hidden: [256, 256]
gamma: 0.99
rho: 0.995
batch_size: 256
replay_size: 1000000
lr_critic: 3.0e-4
lr_actor: 3.0e-4
lr_alpha: 3.0e-4
alpha_init: 1.0
target_entropy: null
critics: 2
