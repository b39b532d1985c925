# DDPG on [s_t, s_t - s_{t-1}] of the learned state (thesis 5.4.3): the pendulum's learned state holds the
# pole's position, and balancing it needs its speed too. The difference is zero at an episode's first step.
defaults:
  - srl
  - _self_
velocity: true
tag: ${priors.name}-${encoder.name}-velocity
