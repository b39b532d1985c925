# state=srl with a second learned state beside the encoder's: DDPG sees [phi(o), phi_2(o)], phi_2 the encoder of
# the room's train-srl run <state.beside>-seed<seed> (by default set 3's early-fusion encoder, a single
# observation's pose). Not the thesis's method: an option for a recurrent encoder whose state remembers what
# the episode showed but places the robot less well than one observation does. Train both encoders first; its
# runs are named <priors>-<encoder>+<beside>-...
defaults:
  - srl
  - _self_

beside: set3-early_fusion
tag: ${priors.name}-${encoder.name}+${state.beside}
