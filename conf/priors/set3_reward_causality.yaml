# Set 3 with the first continuous causality prior, eq. 3.14 (with |r1 - r2|), which the thesis found to
# let the reward difference dominate in the large square (5.2.2) and replaced by eq. 5.1.
name: set3_reward_causality
description: "continuous with causality eq. 3.14 (eqs. 3.11, 3.14, 3.12, 3.13)"
weights:
  temporal_coherence_continuous: 1.0
  causality_continuous_reward: 1.0
  proportionality_continuous: 1.0
  repeatability_continuous: 1.0
l2_weight: 1.0e-5                      # w5
