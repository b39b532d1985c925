# srl evaluate: metrics of an SRL run (representation vs ground truth) and/or an RL run (hits, rewards).
# The runs are found like the stages name them: srl_run from priors/encoder/seed, rl_run from state/target/seed.
# Writes metrics.json (+ pc_correlation.csv, explained_variance.csv for SRL runs) into each run's folder.
defaults:
  - evaluate_schema
  - env: small_square
  - robot: waffle_pi
  - priors: set3
  - encoder: early_fusion
  - optional method: null
  - state: srl
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_

what: all                     # srl | rl | all
seed: 0
srl_run: ${srl_run:${priors.name},${encoder.name},${seed}}
learner: ddpg                # the RL run's learner (rl.name of its train-rl: ddpg, td3, sac): part of its name
rl_seed: null                # the RL run's learner seed (rl.seed of its train-rl; null: seed): part of its name
rl_run: ${rl_run:${state.tag},${env.target},${seed},${learner},${rl_seed}}
test_dataset: ""              # e.g. test: outputs/<env>/data/test.npz, gathered with `srl collect policy=actor`
near_wall_m: 0.5              # near-wall subset: closest lidar reading below this (thesis 5.20)
last_episodes: 100
knn:
  k: 5
  samples: 2000
out_root: outputs

hydra:
  help:
    app_name: srl evaluate
    header: |
      srl evaluate: metrics of an SRL run and/or an RL run (thesis 3.3.1, 5, appendix E).
      Usage: srl evaluate [env=..] [priors=..] [encoder=..] [state=gt|srl] [what=srl|rl|all] [test_dataset=..]
  job:
    name: evaluate
