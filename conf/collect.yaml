# srl collect: fill an SRL memory (o_t, a_t, r_{t+1}, d) by random exploration with OU noise (thesis 4.2.2).
# Writes outputs/<env>/data/<name>.npz, <name>.yaml (this config, resolved) and <name>.preview.png.
defaults:
  - collect_schema
  - env: small_square
  - robot: waffle_pi
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_
  - size: thesis             # after _self_: size=quick: reduced sizes, minutes on a laptop (conf/size/)
  - optional size/collect@_global_: ${size}

samples: ${oc.select:env.gym.samples,30000}  # transitions to store (thesis: 30000 per room; a gym task's own count)
name: train           # dataset file name under outputs/<env>/data/
seed: 0
overwrite: false      # replace an existing dataset that was collected with another config
out_root: outputs
# Eq. 4.1 in normalised action units: each action dimension is clip(x, -1, 1) mapped onto its limits,
# so mu = 0 centres v on v_max / 2 and w on 0. The noise restarts every episode. A slow reversion (theta
# 0.05) keeps turns going long enough to face every wall: in the small square the rarest eighth of headings
# holds 3.9% of 10000 samples, against 1.2% with theta 0.15, sigma 0.3.
noise:
  theta: 0.05
  sigma: 0.2
  mu: 0.0
  dt: 1.0
preview_frames: 8     # camera frames (with their lidar scans) shown in the preview figure
# A test set gathered by a trained policy (appendix E.1): policy=actor actor_run=<run under outputs/<env>/rl/>
# acts with that actor (on its own state source) plus its OU noise schedule; the noise above is then unused.
policy: random        # random | actor
actor_run: ""

hydra:
  help:
    app_name: srl collect
    header: |
      srl collect: fill an SRL memory by random OU exploration of a room (thesis 4.2.2).
      Writes outputs/<env>/data/<name>.npz (+ .yaml, .preview.png). Usage: srl collect [key=value ...]
  job:
    name: collect
