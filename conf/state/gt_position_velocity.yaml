# A control for the pendulum's [s, s - s_prev] (thesis 5.4.3): DDPG sees the exact position (cos theta, sin theta)
# and its difference from the step before, instead of a learned state's. It tells the formulation apart from
# the encoder: where this balances and the learned state does not, the encoder is what falls short.
# Gym tasks only (state.ground_truth names entries of the task's ground truth). Runs: gt-position-velocity-...
defaults:
  - gt
  - _self_
ground_truth: [cos_theta, sin_theta]
velocity: true
tag: gt-position-velocity
