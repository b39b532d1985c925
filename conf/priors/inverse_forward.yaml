# Inverse + forward model (SRL Zoo's `--losses forward inverse`, its fwd_inv_model): the inverse model keeps the
# state from collapsing, the forward model makes it predictable. Equal weights.
name: inverse_forward
description: "inverse + forward model, equal weights (SRL Zoo)"
weights: {}
objective:
  inverse: 1.0
  forward: 1.0
model_hidden: [32, 16]
l2_weight: 1.0e-5
lr: 5.0e-4
batch_size: 256
epochs: 20
