# The reward-prediction baseline (SRL Zoo's `--losses reward`): an MLP predicts r_{t+1} from (s_t, s_{t+1});
# MSE (the reward of eq. 4.3 is continuous; SRL Zoo classifies positive or not).
name: reward
description: "reward model: r_t+1 from (s_t, s_t+1) (SRL Zoo)"
weights: {}
objective:
  reward: 1.0
l2_weight: 1.0e-5
