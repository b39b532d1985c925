# As state=srl_velocity, with the difference as a rate: DDPG sees [s_t, (s_t - s_{t-1}) / dt], here with dt
# Pendulum-v1's 0.05 s step (another task: state.velocity_scale=<1 / its dt>). The speed is then on the scale of
# the state itself rather than one step's small change (a point on a circle of radius r moves by at most 0.4 r
# in one of the pendulum's steps). Not the thesis's method, which feeds the plain difference
# (state=srl_velocity): an option for tasks with short steps. Runs are named <priors>-<encoder>-velocity-rate-...
defaults:
  - srl_velocity
  - _self_
velocity_scale: 20.0
tag: ${priors.name}-${encoder.name}-velocity-rate
