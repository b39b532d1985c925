# state=srl with the learned state standardized: DDPG sees (phi(o) - mean) / std per dimension, the mean and
# std of the encoder's states on its own training data (states.npz). Not the thesis's method: an option for
# learned states whose dimensions differ much in scale. Its runs are named <priors>-<encoder>-standardized-...
defaults:
  - srl
  - _self_

tag: ${priors.name}-${encoder.name}-standardized
standardize: true
