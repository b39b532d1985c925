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
lr: 1.0e-3
# Delta r_t: next = r_{t+2} - r_{t+1} (algorithm 4's r_{S+1} - r_S over entries that store r_{t+1}),
# eq3_5 = r_{t+1} - r_t (eq. 3.5, beside Delta s_t = s_{t+1} - s_t)
