# logger=tensorboard: each run's losses per epoch or episode metrics per episode, its config (text) and figures
# (images) as TensorBoard event files in <save_dir>/<env>/<srl|rl>/<run>/. View: tensorboard --logdir <save_dir>
kind: tensorboard
save_dir: ${out_root}/tensorboard
