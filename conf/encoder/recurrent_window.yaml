# Fig. 4.8's recurrent encoder (method=recurrent_window trains it 10 epochs instead of 30, priors
# set3_recurrent_short), whose states see the episode's last L observations from the zero hidden state
# (context window) instead of carrying the hidden state through the whole episode: every training sample
# saw exactly that. In an earlier version, on the one-colour L-shape with one encoder seed, its policies hit
# the target most of the recurrent encoders tried (not yet regenerated over seeds).
defaults:
  - recurrent
  - _self_

name: recurrent_window
context: window
