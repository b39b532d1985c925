# Appendix D: the original priors with their conditions dropped and nothing in their place (D.1-D.4).
name: no_conditions
description: "condition-free (eqs. D.1, D.4, D.2, D.3)"
weights:
  temporal_coherence: 1.0
  causality_unconditioned: 1.0
  proportionality_unconditioned: 1.0
  repeatability_unconditioned: 1.0
l2_weight: 1.0e-5                      # w5
eps: 0.01
kappa: 0.01
mu: 0.1
alpha: 2.0
beta: 10.0
lr: 5.0e-4
batch_size: 256
epochs: 20
split_size: 1000
