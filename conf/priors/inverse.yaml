# The inverse-model baseline (SRL Zoo's `--losses inverse`; Lesort et al. 2018, 3.3): an MLP predicts a_t from
# (s_t, s_{t+1}); MSE on the continuous action (v, w). No robotic prior.
name: inverse
description: "inverse model: a_t from (s_t, s_t+1) (SRL Zoo)"
weights: {}
objective:
  inverse: 1.0
model_hidden: [32, 16]     # SRL Zoo's reward net widths (its inverse net is linear)
l2_weight: 1.0e-5
lr: 5.0e-4
batch_size: 256
epochs: 20
