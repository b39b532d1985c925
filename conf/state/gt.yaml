# The thesis's baseline: DDPG sees the ground truth (x_r, y_r, theta_r, x_t, y_t). No camera is rendered.
source: gt
tag: gt
heading: angle   # angle: theta_r as the thesis; sincos: (cos theta_r, sin theta_r), continuous at +-pi
