# The Hydra settings every srl command shares; each command's own file adds its help text and job name.
# Runs write where the command says (outputs/...), never into a Hydra run folder; multiruns go to
# <out_root>/multirun/<command>/<n>/ unless hydra.sweep.dir says otherwise.
defaults:
  - override job_logging: none
  - override hydra_logging: none

job:
  chdir: false
run:
  dir: .
sweep:
  dir: ${out_root}/multirun/${hydra.job.name}
  subdir: ${hydra.job.num}
output_subdir: null
