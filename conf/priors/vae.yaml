# The (beta-)VAE baseline (SRL Zoo's `--losses vae`; Kingma & Welling 2014, Higgins et al. 2017): the encoder's
# output is the posterior mean; the variance is one learned log-variance per state dimension (docs/methods.md).
# Loss: the summed squared reconstruction error of o_t and o_{t+1} from a sampled state plus beta * KL to N(0, I).
name: vae
description: "VAE: reconstruction + beta * KL, the encoder gives the posterior mean (SRL Zoo)"
weights: {}
objective:
  vae: 1.0
l2_weight: 1.0e-5
