# Thesis fig. C.1a. The large square with a visual feature on the north wall next to target 2: a
# magenta panel, visual only (the lidar does not see it), that makes poses near target 2 observable.
defaults:
  - large_square
  - _self_

name: large_square_feature
description: "large square with a visual feature near target 2 (thesis C.1a)"
blocks:
  - {center: [0.0, 2.99], size_m: [0.8, 0.02, 0.6], color: [0.85, 0.15, 0.75], collision: false}
target: 1
