# srl sweep: the whole pipeline (collect -> train-srl -> train-rl -> evaluate -> plot) as one Hydra job.
# Every stage is skipped when its artefact exists with the same config. With -m, each job records itself
# in <sweep dir>/<n>/job.json and the multirun ends with summary.csv / summary.md / summary.png there.
#   srl sweep -m priors=set1,set2,set3,set4 env=small_square,l_shape,large_square seed=0,1,2
#   srl sweep -m ... hydra/launcher=joblib            (parallel jobs on this machine)
#   srl sweep -m ... hydra/launcher=submitit_slurm    (a cluster; see docs/guide.md)
defaults:
  - sweep_schema
  - env: small_square
  - robot: waffle_pi
  - priors: set3
  - encoder: early_fusion
  - optional method: null
  - rl: ddpg
  - state: srl
  - logger: csv              # the stages' experiment tracker: csv | tensorboard | mlflow
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_
  - size: thesis             # after _self_: size=quick: reduced sizes, minutes on a laptop (conf/size/)
  - optional size/sweep@_global_: ${size}

seed: 0
dataset: train                # outputs/<env>/data/<dataset>.npz
threads: 1                    # torch CPU threads per job: two jobs fill two cores; results do not depend on the launcher
precision: auto               # train-srl's and train-rl's precision (auto: bf16 where the hardware has it)
out_root: outputs
stages: [collect, train_srl, train_rl, evaluate, plot]
archive_to: null              # results/<name>: skip the jobs whose runs it holds, archive the others as they end
resume: false                 # true: train-srl/train-rl runs a killed job left unfinished go on from their checkpoint
objective: null               # a metric the job returns for an optimising sweeper: gtc_mean, knn_mse, hits_last100 (+experiment=tune_weights)
# Keys for one stage, as that command takes them (the same defaults): collect.samples=5000,
# train_rl.checkpoint_every=25; a key not listed here is added with +, e.g. +collect.noise.sigma=0.5.
collect: {samples: '${oc.select:env.gym.samples,30000}', preview_frames: 8, seed: 0}   # one dataset per room, shared by every seed
train_srl: {max_samples: 0}
train_rl: {checkpoint_every: 10}
evaluate: {near_wall_m: 0.5, test_dataset: ""}
plot: {tsne_samples: 3000}

hydra:
  help:
    app_name: srl sweep
    header: |
      srl sweep: the whole pipeline as one Hydra job; with -m, the thesis's experiment matrix and its summary.
      Usage: srl sweep [-m] [env=..] [priors=..] [state=..] [seed=..] [collect.samples=..] [hydra/launcher=joblib]
  job:
    name: sweep
    env_set:                  # one thread per job for the libraries that read these
      OMP_NUM_THREADS: "1"
      MKL_NUM_THREADS: "1"
  callbacks:
    summary:
      _target_: srlcli.multirun.SweepSummary
