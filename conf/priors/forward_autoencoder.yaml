# Forward model + autoencoder, the combination the thesis's future work suggests (6.1): the reconstruction keeps
# the state informative, the forward model makes it predictable from the action. Equal weights.
name: forward_autoencoder
description: "forward model + autoencoder, equal weights (thesis 6.1's suggestion)"
weights: {}
objective:
  forward: 1.0
  autoencoder: 1.0
decoder_hidden: [50, 50]
model_hidden: [32, 16]
l2_weight: 1.0e-5
lr: 5.0e-4
batch_size: 256
epochs: 20
