# Algorithm 5: as state=srl, and every `every` episodes the encoder is retrained with the priors group's
# settings (for `epochs` epochs) on an SRL memory filled during RL (FIFO of `memory` samples); then the
# replay memory is cleared and the noise schedule restarts (4.2.1). init=random starts from random weights.
source: srl
tag: ${priors.name}-${encoder.name}-online
encoder_run: ${srl_run:${priors.name},${encoder.name},${seed}}
online:
  enabled: true
