# The thesis's baseline: DDPG sees the ground truth (x_r, y_r, theta_r, x_t, y_t). No camera is rendered.
source: gt
tag: gt
