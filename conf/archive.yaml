# srl archive: the finished runs of sweep folders into the repository's archive, one gzip'd JSON file per run
# (record, config, provenance, episodes, SRL losses, metrics; no weights): <root>/<name>/. Append-only.
#   srl archive sweeps=[outputs/multirun/gt] name=ground_truth
defaults:
  - archive_schema
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_

sweeps: []                    # multirun folders (hydra.sweep.dir)
name: ???                     # the collection: <root>/<name>/
root: results                 # the archive, committed with the repository

hydra:
  help:
    app_name: srl archive
    header: |
      srl archive: the finished runs of sweep folders into the repository's archive (results/<name>/), one file
      per run. Usage: srl archive sweeps=[outputs/multirun/a,outputs/multirun/b] name=<collection>
  job:
    name: archive
