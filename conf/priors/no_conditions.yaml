# Appendix D: the original priors with their conditions dropped and nothing in their place (D.1-D.4).
name: no_conditions
description: "condition-free (eqs. D.1, D.4, D.2, D.3)"
weights:
  temporal_coherence: 1.0
  causality_unconditioned: 1.0
  proportionality_unconditioned: 1.0
  repeatability_unconditioned: 1.0
l2_weight: 1.0e-5                      # w5
