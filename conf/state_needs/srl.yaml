# @package _global_
# What a train-rl run on a learned state reads beside it (chosen by conf/train_rl.yaml as `state_needs:
# ${state}`): the train-srl run of a prior set and an encoder, with the typed schema that holds both. A
# ground-truth state has no file here, so its run's config has no prior set and no encoder.
defaults:
  - /train_rl_learned_schema
  - /priors: set3
  - /encoder: early_fusion
