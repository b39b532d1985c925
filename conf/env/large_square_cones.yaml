# Thesis fig. 4.3b. The large square's size with one-colour, unshaded (so symmetric) walls and three
# coloured blocks: poses from which a block is in view are observable, the rest only through memory.
defaults:
  - large_square
  - _self_

name: large_square_cones
description: "large square, one colour, three coloured blocks (thesis 4.3b)"
walls:
  - {start: [-3.05, -3.05], end: [3.05, -3.05], color: [0.55, 0.60, 0.75]}
  - {start: [3.05, -3.05], end: [3.05, 3.05], color: [0.55, 0.60, 0.75]}
  - {start: [3.05, 3.05], end: [-3.05, 3.05], color: [0.55, 0.60, 0.75]}
  - {start: [-3.05, 3.05], end: [-3.05, -3.05], color: [0.55, 0.60, 0.75]}
blocks:
  - {center: [-1.0, 1.8], size_m: [0.3, 0.3, 0.5], color: [0.85, 0.15, 0.10]}
  - {center: [1.8, -1.0], size_m: [0.3, 0.3, 0.5], color: [0.10, 0.70, 0.15]}
  - {center: [-1.8, 0.2], size_m: [0.3, 0.3, 0.5], color: [0.95, 0.60, 0.05]}
shading: false
sequence_length: 16           # recurrent encoder's training length L (4.2.3, 5.4: the cones needed 16)
