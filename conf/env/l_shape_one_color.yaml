# Thesis fig. 4.3a. The L-shape with every wall one colour and no shading, so the camera cannot tell the
# walls apart: only the shape of the corridors (camera and lidar) and memory disambiguate the pose.
defaults:
  - l_shape
  - _self_

name: l_shape_one_color
description: "L-shape, one colour, no shading (thesis 4.3a)"
walls:
  - {start: [-0.05, -0.05], end: [-0.05, 3.65], color: [0.55, 0.60, 0.75]}
  - {start: [-0.05, 3.65], end: [2.05, 3.65], color: [0.55, 0.60, 0.75]}
  - {start: [2.05, 3.65], end: [2.05, 2.05], color: [0.55, 0.60, 0.75]}
  - {start: [2.05, 2.05], end: [3.65, 2.05], color: [0.55, 0.60, 0.75]}
  - {start: [3.65, 2.05], end: [3.65, -0.05], color: [0.55, 0.60, 0.75]}
  - {start: [3.65, -0.05], end: [-0.05, -0.05], color: [0.55, 0.60, 0.75]}
shading: false
sequence_length: 8           # recurrent encoder's training length L (4.2.3)
