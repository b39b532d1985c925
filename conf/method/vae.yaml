# @package _global_
# SRL baseline (docs/methods.md): the configured encoder as a VAE's posterior mean, priors=vae: reconstruction
# plus beta * KL, a learned log-variance per state dimension (SRL Zoo; Kingma & Welling 2014).
defaults:
  - override /priors: vae
