# srl plot: the thesis's figures of an SRL run and/or an RL run, into each run's figures/ folder.
# The runs are found like the stages name them: srl_run from priors/encoder/seed, rl_run from state/target/seed.
# Figures newer than their inputs are kept.
defaults:
  - plot_schema
  - env: small_square
  - robot: waffle_pi
  - priors: set3
  - encoder: early_fusion
  - optional method: null
  - state: srl
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - _self_

what: all                     # srl | rl | all
seed: 0
srl_run: ${priors.name}-${encoder.name}-seed${seed}
rl_run: ${state.tag}-target${env.target}-seed${seed}
test_dataset: ""              # e.g. test: outputs/<env>/data/test.npz, gathered with `srl collect policy=actor`
near_wall_m: 0.5              # near-wall subset: closest lidar reading below this (thesis 5.20)
last_episodes: 100
tsne_samples: 3000            # samples in the t-SNE figure
knn:
  k: 5
  samples: 2000
out_root: outputs

hydra:
  help:
    app_name: srl plot
    header: |
      srl plot: PCA, t-SNE, explained variance, near-wall, reward and position figures (thesis 5, B, E).
      Usage: srl plot [env=..] [priors=..] [encoder=..] [state=gt|srl] [what=srl|rl|all] [test_dataset=..]
  job:
    name: plot
    chdir: false
  run:
    dir: .
  sweep:
    dir: ${out_root}/multirun/plot
    subdir: ${hydra.job.num}
  output_subdir: null
