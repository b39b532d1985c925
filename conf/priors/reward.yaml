# The reward-prediction baseline (SRL Zoo's `--losses reward`): an MLP predicts r_{t+1} from (s_t, s_{t+1});
# MSE (the reward of eq. 4.3 is continuous; SRL Zoo classifies positive or not).
name: reward
description: "reward model: r_t+1 from (s_t, s_t+1) (SRL Zoo)"
weights: {}
objective:
  reward: 1.0
model_hidden: [32, 16]     # SRL Zoo's reward net
l2_weight: 1.0e-5
lr: 5.0e-4
batch_size: 256
epochs: 20
