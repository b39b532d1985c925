# @package _global_
# The quick pipeline of `make run`: the small square at reduced sizes (a few minutes on a 2-core laptop),
# under outputs/quick/ so it never mixes with thesis-scale runs.  srl sweep +experiment=quick
out_root: outputs/quick
collect: {samples: 10000}
priors: {epochs: 10}
rl:
  episodes: 250
plot: {tsne_samples: 1500}
