# @package _global_
# The memory room (conf/env/t_maze.yaml) over five seeds: a single-observation encoder (early fusion, set 3)
# against the recurrent one, each through DDPG with the path-distance step reward for 2000 episodes, the setting
# under which DDPG on the ground truth solves the room (5 seeds: 100, 98, 100, 100, 100; docs/results/t_maze.md).
# The ground-truth row, the same way: srl sweep -m env=t_maze state=gt rl.reward.distance=path rl.episodes=2000
#   state.tag=gt-path-2000 seed=0,1,2,3,4.
#   srl sweep -m +experiment=memory_room [hydra/launcher=joblib]
#   srl sweep -m +experiment=memory_room method=recurrent priors.sequences=episode priors.tbptt=20
rl:
  episodes: 2000
  reward:
    distance: path
hydra:
  sweep:
    dir: ${out_root}/multirun/memory_room
  sweeper:
    params:
      env: t_maze
      method: early_fusion,recurrent
      seed: 0,1,2,3,4
