# srl plot: the thesis's figures of an SRL run and/or an RL run, into each run's figures/ folder.
# Every key of `srl evaluate` (conf/evaluate.yaml) with its default, so that plot finds the runs evaluate
# finds; plus the t-SNE sample count. Figures newer than their inputs are kept.
defaults:
  - evaluate
  - plot_schema
  - logger: csv              # experiment tracker: csv (the run's files only) | tensorboard | mlflow
  - _self_

tsne_samples: 3000            # samples in the t-SNE figure
video:                        # videos of RL episodes, figures/episode_<n>.<format>: map and track, camera, lidar
  episodes: []                # episode numbers and/or first, median, last; []: none (a video takes a while)
  format: gif                 # gif | mp4 (mp4 needs ffmpeg on PATH)
  fps: 5                      # video frames per second, one frame per episode step

hydra:
  help:
    app_name: srl plot
    header: |
      srl plot: PCA, t-SNE, explained variance, near-wall, reward and position figures (thesis 5, B, E).
      Usage: srl plot [env=..] [priors=..] [encoder=..] [state=gt|srl] [what=srl|rl|all] [test_dataset=..]
  job:
    name: plot
