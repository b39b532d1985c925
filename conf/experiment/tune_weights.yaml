# @package _global_
# Prior-weight search with Optuna: every nonzero weight of the chosen prior set, log-uniform from 0.1x to 10x its
# value, and its lr from 0.2x to 5x (srlcli/tuning.py), searched by TPE over n_trials trials of collect,
# train-srl and evaluate in one room on one dataset and seed, maximising the representation's GTC mean.
#   srl sweep -m hydra/sweeper=optuna +experiment=tune_weights [env=small_square] [priors=set3] [priors.epochs=5]
#   srl sweep -m +experiment=tune_weights objective=knn_mse hydra.sweeper.direction=minimize
#   srl sweep +experiment=tune_weights           (no -m: the set's own weights, the same way: the value to beat)
# The study is stored in study.db in the multirun's folder; the same command again loads it and adds
# n_trials more. At the end the multirun writes study.csv, study.png and best_trial.yaml there and prints
# the best trial with the `srl sweep` command that takes its weights through DDPG.
# Another search space: hydra.sweeper.custom_search_space=null '+hydra.sweeper.params.priors.lr=interval(1e-4,1e-3)'.
defaults:
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe

stages: [collect, train_srl, evaluate]
objective: gtc_mean
priors:
  # Each trial's runs are named after its weights and lr (set3_w<8 hex digits>), so trials never share a folder
  # and a trial the study proposes again finds its run already trained.
  name: ${hydra:runtime.choices.priors}_w${digest:${priors.weights},${priors.lr}}

hydra:
  sweep:
    dir: ${out_root}/multirun/tune_weights_${env.name}_${hydra.runtime.choices.priors}
  sweeper:
    direction: maximize
    study_name: tune_weights_${env.name}_${hydra.runtime.choices.priors}_${objective}_seed${seed}  # one study an objective
    storage: sqlite:///${hydra.sweep.dir}/study.db
    n_trials: 20
    n_jobs: 2                 # trials per batch: two at once under hydra/launcher=joblib
    max_failure_rate: 0.25    # a trial whose encoder gives no finite objective is recorded as failed
    custom_search_space: srlcli.tuning.prior_weights_space
    sampler:
      seed: ${seed}
