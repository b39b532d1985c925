# srl pages: every results page of the repository made again from the archive, by the report commands the
# manifest lists (results/pages.yaml); check=true makes them in a scratch folder and compares them, byte for
# byte, with the committed pages (tables and markdown), exit 2 naming each that differs.
#   srl pages                  (make results)
#   srl pages check=true
defaults:
  - pages_schema
  - hydra: srl              # conf/hydra/srl.yaml: the settings every command shares
  - _self_

manifest: results/pages.yaml
check: false

hydra:
  help:
    app_name: srl pages
    header: |
      srl pages: the repository's results pages made again from the archive (results/pages.yaml lists them).
      Usage: srl pages [check=true]
  job:
    name: pages
