# Thesis 5.4.3: Gymnasium's LunarLanderContinuous-v3 from pixels. The camera is the task's own rendering
# (600 x 400, headless) area-resized to 100 x 100 RGB; the ground truth, for evaluation and the ground-truth
# baseline only, is the task's 8-D observation. The landscape changes every episode. An episode ends at
# Gymnasium's 1000 steps, in a crash (-100: outcome collision) or with the lander at rest (+100: outcome target,
# counted as a hit). The action is (main engine, lateral engines), each in [-1, 1].
name: lunar_lander
description: "Gymnasium LunarLanderContinuous-v3 from 100 x 100 RGB frames"
gym:
  id: LunarLanderContinuous-v3
  ground_truth: [x, y, vx, vy, angle, angular_velocity, left_leg, right_leg]
  samples: 25500          # srl collect's default here: the thesis's count
  target_reward: 100.0
walls: []
targets: []
max_steps: 1000
