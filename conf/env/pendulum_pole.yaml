# The pendulum of conf/env/pendulum.yaml with the pole alone in its frame. Gymnasium draws the last torque as an
# arrow round the pivot, so the pendulum's frame shows the agent's own previous action too, and an encoder
# trained with the priors keeps it: on set 3's pendulum states (rgb_pooled_small, 5 epochs, seeds 0-2) `srl
# evaluate env=pendulum what=srl encoder=rgb_pooled_small seed=S` gives previous_action_r2 (a 10-NN regression
# of the previous torque from the state) 0.70, 0.69 and 0.70. In [s, s - s_prev] the arrow's change then mixes
# with the pole's.
# Not the thesis's frame (its gym drew the arrow too): an option, named by this task's name.
defaults:
  - pendulum
  - _self_
name: pendulum_pole
description: "Gymnasium Pendulum-v1 from 100 x 100 RGB frames, without the torque arrow"
gym:
  draw_action: false
