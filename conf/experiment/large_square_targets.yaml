# @package _global_
# Appendix F and RQ2 (5.3): one set-3 encoder of the large square serves both targets (env.target=0 is the
# thesis's target 1 near a corner, 1 its target 2 near the middle of a wall).
#   srl sweep -m +experiment=large_square_targets
hydra:
  sweep:
    dir: ${out_root}/multirun/large_square_targets
  sweeper:
    params:
      env: large_square
      env.target: 0,1
      seed: 0,1,2
