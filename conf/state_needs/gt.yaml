# @package _global_
# What a train-rl run reads beside its state, chosen by conf/train_rl.yaml after the state (`state_needs:
# ${state}`): DDPG on the ground truth reads no encoder, so the run's config has no prior set and no encoder.
# A learned state has no file here and keeps both.
priors: null
encoder: null
