# Prior set 3 as the thesis trained the recurrent encoder (4.2.3): temporal coherence off (w1 = 0),
# causality, proportionality and repeatability at 1; lr 3e-4, batch 128 sequences, 30 epochs. Sequences
# longer than 16 halve the batch and lr per doubling of the length (applied when training).
defaults:
  - set3
  - _self_

name: set3_recurrent
description: "set 3 for the recurrent encoder: w = 0/1/1/1 (4.2.3)"
weights:
  temporal_coherence_continuous: 0.0   # w1
  causality_continuous: 1.0            # w2
  proportionality_continuous: 1.0      # w3
  repeatability_continuous: 1.0        # w4
lr: 3.0e-4
batch_size: 128
epochs: 30
