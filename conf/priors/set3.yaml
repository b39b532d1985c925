# Prior set 3 (4.1.1, 5.2.2): the continuous priors: temporal coherence 3.11, causality 5.1 (3.14 without
# the unbounded |r1 - r2| term, the thesis's final choice), proportionality 3.12, repeatability 3.13.
name: set3
description: "continuous, action-weighted (eqs. 3.11, 5.1, 3.12, 3.13)"
weights:
  temporal_coherence_continuous: 1.0   # w1
  causality_continuous: 1.0            # w2
  proportionality_continuous: 1.0      # w3
  repeatability_continuous: 1.0        # w4
l2_weight: 1.0e-5                      # w5
