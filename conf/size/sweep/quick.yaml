# @package _global_
# srl sweep size=quick: the pipeline at make run's sizes
collect: {samples: 10000}
priors: {epochs: 10}
plot: {tsne_samples: 1500}
