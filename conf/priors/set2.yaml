# Prior set 2 (4.1.1): proportionality and repeatability matched on reward variation (eqs. 3.5, 3.6, after
# Lesort et al.), causality 3.9 on actions and reward difference, temporal coherence 3.1.
name: set2
description: "conditional, reward-variation matched (eqs. 3.1, 3.9, 3.5, 3.6)"
weights:
  temporal_coherence: 1.0
  causality_action_reward: 5.0
  proportionality_reward: 5.0
  repeatability_reward: 5.0
l2_weight: 1.0e-5                # w5
eps: 0.01
kappa: 0.01
mu: 0.1
alpha: 2.0
beta: 10.0
lr: 1.0e-3
batch_size: 256
epochs: 20
split_size: 1000
