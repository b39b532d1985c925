# As state=gt_position_velocity with the difference as a rate per second, (s_t - s_{t-1}) / 0.05 s, as
# state=srl_velocity_rate does for the learned state. Runs: gt-position-velocity-rate-...
defaults:
  - gt_position_velocity
  - _self_
velocity_scale: 20.0
tag: gt-position-velocity-rate
