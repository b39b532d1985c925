# Prior set 1 (4.1.1): the priors of Jonschkowski & Brock with conditions relaxed for continuous actions:
# temporal coherence 3.1, causality 3.9, proportionality 3.8, repeatability 3.10. Thesis 4.2.2 values.
name: set1
description: "conditional, action-matched (eqs. 3.1, 3.9, 3.8, 3.10)"
weights:
  temporal_coherence: 1.0        # w1
  causality_action_reward: 5.0   # w2
  proportionality_action: 5.0    # w3
  repeatability_action: 5.0      # w4
l2_weight: 1.0e-5                # w5
lr: 1.0e-3
