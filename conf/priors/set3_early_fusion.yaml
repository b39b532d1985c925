# Set 3 as tuned for the early-fusion encoder (5.5.2): weights 1/2/1/1, L2 weight 1e-6.
name: set3_early_fusion
description: "set 3 tuned for the early-fusion encoder (5.5.2)"
weights:
  temporal_coherence_continuous: 1.0
  causality_continuous: 2.0
  proportionality_continuous: 1.0
  repeatability_continuous: 1.0
l2_weight: 1.0e-6
