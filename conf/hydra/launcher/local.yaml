# @package hydra.launcher
# submitit_local with the same resources as slurm.yaml: the cluster path, tried on this machine first.
#   srl sweep -m seed=0,1 hydra/launcher=local
defaults:
  - submitit_local
timeout_min: 180
cpus_per_task: 1
mem_gb: 8
