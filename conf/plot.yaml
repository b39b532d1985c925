# srl plot: the thesis's figures of an SRL run and/or an RL run, into each run's figures/ folder.
# Every key of `srl evaluate` (conf/evaluate.yaml) with its default, so that plot finds the runs evaluate
# finds; plus the t-SNE sample count. Figures newer than their inputs are kept.
defaults:
  - evaluate
  - plot_schema
  - _self_

tsne_samples: 3000            # samples in the t-SNE figure

hydra:
  help:
    app_name: srl plot
    header: |
      srl plot: PCA, t-SNE, explained variance, near-wall, reward and position figures (thesis 5, B, E).
      Usage: srl plot [env=..] [priors=..] [encoder=..] [state=gt|srl] [what=srl|rl|all] [test_dataset=..]
  job:
    name: plot
