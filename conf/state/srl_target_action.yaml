# state=srl with what the thesis's public code gave its DDPG besides the learned state: the target position
# (x_t, y_t) and the previous action (v, w), zeros at an episode's start. The thesis's text gives DDPG the
# learned state alone. Its runs are named <priors>-<encoder>-target-action-...
defaults:
  - srl
  - _self_

tag: ${priors.name}-${encoder.name}-target-action
append: [target, previous_action]
