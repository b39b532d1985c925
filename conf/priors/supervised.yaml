# The ceiling (SRL Zoo's baselines/supervised.py): the encoder regressed onto the ground-truth pose stored in the
# dataset (x, y, theta in a room, a task's own ground truth): MSE of the first state dimensions against it, each
# pose dimension standardised over the dataset. THE ONE METHOD THAT READS THE GROUND TRUTH: not an SRL method, an
# upper bound for the others.
name: supervised
description: "supervised on the ground-truth pose (reads the ground truth: the ceiling, not SRL)"
weights: {}
objective:
  supervised: 1.0
l2_weight: 1.0e-5
