# Fig. 4.8 (4.2.3): the early-fusion encoder's conv streams (camera and lidar, each to 64 units) feed two
# LSTM layers of 256 units with dropout between and after them, then a linear layer to the 5-D state.
# Trained on sequences of length L (sequence_length; null: the room's env.sequence_length, else 8) with
# the thesis's recurrent hyperparameters: method=recurrent chooses this encoder with priors=set3_recurrent
# (encoder=recurrent alone keeps the prior set given, set 3 by default).
# The hidden state starts at zero at every episode start and is carried through the episode at rollout.
name: recurrent
arch: recurrent
base: early_fusion
lidar_channels: [32]
lstm_hidden: 256
lstm_layers: 2
dropout: 0.2                  # the thesis gives no value
