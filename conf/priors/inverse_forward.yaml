# Inverse + forward model (SRL Zoo's `--losses forward inverse`, its fwd_inv_model): the inverse model keeps the
# state from collapsing, the forward model makes it predictable. Equal weights.
name: inverse_forward
description: "inverse + forward model, equal weights (SRL Zoo)"
weights: {}
objective:
  inverse: 1.0
  forward: 1.0
l2_weight: 1.0e-5
