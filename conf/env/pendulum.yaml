# Thesis 5.4.3: Gymnasium's Pendulum-v1 from pixels. The camera is the task's own rendering (500 x 500, headless)
# area-resized to 100 x 100 RGB (the thesis found 30 x 30 too coarse to balance); the ground truth, for
# evaluation and the ground-truth baseline only, is the task's observation (cos theta, sin theta, theta dot).
# Episodes are Gymnasium's: 200 steps, never terminated early. The action is the torque in [-2, 2].
name: pendulum
description: "Gymnasium Pendulum-v1 from 100 x 100 RGB frames"
gym:
  id: Pendulum-v1
  ground_truth: [cos_theta, sin_theta, theta_dot]
  samples: 18000          # srl collect's default here: the thesis's count
walls: []
targets: []
max_steps: 200
