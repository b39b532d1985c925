# srl compare: SRL runs of one room side by side with the RL runs on them (thesis 5.3, appendix E).
# Default: the non-recurrent set-3 encoder against the recurrent one (RQ2). Writes outputs/<env>/compare/<name>/.
defaults:
  - compare_schema
  - env: large_square
  - robot: waffle_pi
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_

seed: 0
runs: [set3-early_fusion-seed0, set3_recurrent-recurrent-seed0]
rl_runs: []                   # []: each run's `<priors>-<encoder>-target<env.target>-seed<n>`, where it exists
name: rq2
test_dataset: ""              # e.g. test: outputs/<env>/data/test.npz from `srl collect name=test policy=actor`
near_wall_m: 0.5
tsne_samples: 3000
out_root: outputs

hydra:
  help:
    app_name: srl compare
    header: |
      srl compare: SRL runs of one room side by side (PCA, t-SNE, near-wall, test set, tables E.1-E.4) with their
      RL runs' rewards and hits. Usage: srl compare [env=..] [runs=[a,b]] [test_dataset=..] [env.target=i]
  job:
    name: compare
