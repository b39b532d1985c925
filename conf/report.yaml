# srl report: results over seeds from sweep folders: per room and state source the target hits in the last
# 100 episodes (mean, IQM, 95% bootstrap interval), solved-after, GTC and KNN-MSE, the thesis's value and
# verdict beside them, P(one source beats another), reward curves with 95% bands; the sweeps' commands,
# commit and wall time. Writes outputs/report/<name>/ (report.md, report.csv, improvement.csv, *.png).
#   srl report sweeps=[outputs/multirun/rq1,outputs/multirun/gt]
#   srl report archive=[results/ground_truth]     (the archived runs in the repository)
# Runs are pooled into one row where their identity (config digest) and numerics version are the same, across
# commits and machines; rows that differ otherwise are labelled by the keys in which their configs differ.
defaults:
  - report_schema
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_

sweeps: []                    # multirun folders (hydra.sweep.dir), e.g. [outputs/multirun/rq1,outputs/multirun/gt]
archive: []                   # archive folders written by `srl archive`, e.g. [results/ground_truth]
name: report
out: ""                       # "": ${out_root}/report/${name}
markdown: ""                  # also write the markdown here, its figure links relative to it
out_root: outputs
confidence: 0.95
resamples: 10000
seed: 0
solved_hits: 90               # solved: at least this many target hits in the last 100 episodes
min_seeds: 3                  # fewer seeds: numbers, no verdict
window: 10                    # reward curves: moving average over this many episodes
figures: true                 # false: the tables and the markdown as ever, but the figures it links are not drawn
                              # (what srl pages check=true compares: a check, not a report to read)

hydra:
  help:
    app_name: srl report
    header: |
      srl report: results over seeds (IQM, 95% bootstrap intervals, P(improvement)) from sweep folders or the
      archive, the thesis's values beside them. Usage: srl report sweeps=[outputs/multirun/a,outputs/multirun/b]
      [archive=[results/ground_truth]] [name=..]
  job:
    name: report
