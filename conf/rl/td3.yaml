# TD3 (Fujimoto et al. 2018, "Addressing function approximation error in actor-critic methods"): the thesis's
# DDPG (ddpg.yaml: networks, learning rates, replay, noise, update schedule) with the paper's three changes at
# the paper's values: clipped double Q, the actor and targets every 2nd update, target noise 0.2 clipped at 0.5
# (the paper's actions span [-1, 1]; here in units of half each action's range). Not the thesis's method.
defaults:
  - ddpg
  - _self_

name: td3
critics: 2
policy_delay: 2
target_noise: 0.2
target_noise_clip: 0.5
