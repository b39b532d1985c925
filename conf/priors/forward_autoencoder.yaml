# Forward model + autoencoder, the combination the thesis's future work suggests (6.1): the reconstruction keeps
# the state informative, the forward model makes it predictable from the action. Equal weights.
name: forward_autoencoder
description: "forward model + autoencoder, equal weights (thesis 6.1's suggestion)"
weights: {}
objective:
  forward: 1.0
  autoencoder: 1.0
l2_weight: 1.0e-5
