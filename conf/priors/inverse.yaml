# The inverse-model baseline (SRL Zoo's `--losses inverse`; Lesort et al. 2018, 3.3): an MLP predicts a_t from
# (s_t, s_{t+1}); MSE on the continuous action (v, w). No robotic prior.
name: inverse
description: "inverse model: a_t from (s_t, s_t+1) (SRL Zoo)"
weights: {}
objective:
  inverse: 1.0
l2_weight: 1.0e-5
