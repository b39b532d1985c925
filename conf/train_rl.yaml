# srl train-rl: DDPG on the ground-truth state or on a learned state (thesis 4.2.1, algorithm 5).
# Writes outputs/<env>/rl/<run>/: episodes.csv, episodes.png, trajectories.npz, actor.pt, critic.pt, config.yaml,
# and checkpoint.pt while it runs (removed when the run completes).
defaults:
  - train_rl_schema
  - env: small_square
  - robot: waffle_pi
  - rl: ddpg
  - state: gt
  - optional state_needs: ${state}  # a learned state's train-srl run: priors (default set3), encoder (early_fusion)
  - optional method: null
  - logger: csv              # experiment tracker: csv (the run's files only) | tensorboard | mlflow
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_
  - size: thesis             # after _self_: size=quick: reduced sizes, minutes on a laptop (conf/size/)
  - optional size/train_rl@_global_: ${size}

seed: 0
device: auto                  # CUDA when present, else CPU
precision: auto               # the encoder: fp32 at rollout on a CPU (one observation at a time), bf16 in online retraining where it pays; fp32 | bf16
run: ${rl_run:${state.tag},${env.target},${seed},${rl.name},${rl.seed}}
overwrite: false
resume: false                 # continue an interrupted run from its checkpoint.pt
checkpoint_every: 10          # episodes between checkpoints
threads: 1                    # torch CPU threads (0: torch's default); 1 is fastest for 2 x 256 networks
out_root: outputs

hydra:
  help:
    app_name: srl train-rl
    header: |
      srl train-rl: DDPG on the ground-truth state (state=gt) or on a train-srl encoder (state=srl,
      state=srl_online for algorithm 5). Writes outputs/<env>/rl/<run>/.
      Usage: srl train-rl [env=..] [state=gt|srl|srl_online] [priors=..] [encoder=..] [env.target=i] [key=value ...]
  job:
    name: train-rl
