# @package hydra.launcher
# submitit_slurm with what one srl pipeline job needs at thesis scale (one encoder training of ~10 min on
# 2 CPU cores, then DDPG): srl sweep -m +experiment=rq1 hydra/launcher=slurm hydra.launcher.partition=<yours>
# Each job's log (stdout and stderr in one file): <sweep dir>/.submitit/<array id>_<task>/<array id>_<task>_0_log.out
defaults:
  - submitit_slurm
timeout_min: 180
cpus_per_task: 2
mem_gb: 8
nodes: 1
tasks_per_node: 1
array_parallelism: 64
stderr_to_stdout: true
