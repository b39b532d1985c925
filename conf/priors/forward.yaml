# The forward-model baseline (SRL Zoo's `--losses forward`; Lesort et al. 2018, 3.3): an MLP predicts the change
# s_{t+1} - s_t from (s_t, a_t); MSE on s_{t+1}. Alone it can collapse the state to a constant (nothing stops it);
# see forward_autoencoder and inverse_forward.
name: forward
description: "forward model: s_t+1 from (s_t, a_t) (SRL Zoo)"
weights: {}
objective:
  forward: 1.0
l2_weight: 1.0e-5
