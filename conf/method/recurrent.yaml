# @package _global_
# An SRL method: an encoder with the prior set it is trained with. `method=X` chooses both; an explicit
# `priors=` or `encoder=` beside it still wins. Choosing an encoder alone never changes the prior set.
# The recurrent encoder (fig. 4.8) with the thesis's recurrent training (4.2.3): priors set3_recurrent.
defaults:
  - override /encoder: recurrent
  - override /priors: set3_recurrent
