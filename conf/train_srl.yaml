# srl train-srl: learn a state encoder phi(o) -> s from an srl collect dataset with robotic priors only.
# Writes outputs/<env>/srl/<run>/: encoder.pt, losses.csv, states.npz, config.yaml, losses.png.
defaults:
  - train_srl_schema
  - env: small_square
  - robot: waffle_pi
  - priors: set3
  - encoder: early_fusion
  - optional method: null
  - logger: csv              # experiment tracker: csv (the run's files only) | tensorboard | mlflow
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_
  - size: thesis             # after _self_: size=quick: reduced sizes, minutes on a laptop (conf/size/)
  - optional size/train_srl@_global_: ${size}

dataset: train                # outputs/<env>/data/<dataset>.npz
seed: 0
device: auto                  # CUDA when present, else CPU
precision: auto               # conv streams in bfloat16 where the CPU (AMX, AVX512-BF16) or GPU has it; fp32 | bf16
run: ${srl_run:${priors.name},${encoder.name},${seed}}
overwrite: false
resume: false                 # continue an interrupted run from its last finished epoch (train_state.pt)
out_root: outputs
max_samples: 0                # train on the first N samples only (0: all)

hydra:
  help:
    app_name: srl train-srl
    header: |
      srl train-srl: train a state encoder with robotic priors on an srl collect dataset (thesis 3.2, 4.2.2).
      Writes outputs/<env>/srl/<run>/. Usage: srl train-srl [env=..] [priors=set1..set4] [encoder=..] [key=value ...]
  job:
    name: train-srl
