# Prior set 4 (4.1.1): set 3 with e^{-beta ||Delta r1 - Delta r2||^2} weighting proportionality and
# repeatability: the continuous counterpart of set 2.
name: set4
description: "continuous, reward-variation-weighted (eqs. 3.11, 5.1, set-4 3.12, set-4 3.13)"
weights:
  temporal_coherence_continuous: 1.0
  causality_continuous: 1.0
  proportionality_continuous_reward: 1.0
  repeatability_continuous_reward: 1.0
l2_weight: 1.0e-5                      # w5
# Delta r_t: next = r_{t+2} - r_{t+1} (algorithm 4's r_{S+1} - r_S over entries that store r_{t+1}),
# eq3_5 = r_{t+1} - r_t (eq. 3.5, beside Delta s_t = s_{t+1} - s_t)
