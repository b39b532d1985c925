# The autoencoder baseline (SRL Zoo's `--losses autoencoder`; Lesort et al. 2018, 3.1): a decoder from the state
# back to the camera and the lidar (an MLP, SRL Zoo's DenseAutoEncoder decoder), the MSE of the reconstruction
# of o_t and o_{t+1}. No robotic prior. Same encoder, data, lr, batch, epochs and L2 as prior set 3.
name: autoencoder
description: "autoencoder: MSE reconstruction of camera and lidar from the state (SRL Zoo)"
weights: {}
objective:
  autoencoder: 1.0
l2_weight: 1.0e-5          # w5, as set 3 (on the encoder's weights)
