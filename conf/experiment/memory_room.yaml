# @package _global_
# The memory room (conf/env/t_maze.yaml) over five seeds: a single-observation encoder (early fusion, set 3)
# against the recurrent one, each through DDPG with the path-distance step reward for 2000 episodes, the setting
# under which DDPG on the ground truth solves the room (5 seeds: 100, 98, 100, 100, 100; docs/results/t_maze.md).
# The ground-truth row, the same way: srl sweep -m env=t_maze state=gt rl.reward.distance=path rl.episodes=2000
#   state.tag=gt-path-2000 seed=0,1,2,3,4.
# The pose-alone row (the limit of a state that forgets the cue): srl sweep -m env=t_maze state=gt_pose
#   rl.reward.distance=path rl.episodes=2000 seed=0,1,2,3,4.
#   srl sweep -m +experiment=memory_room method=early_fusion [hydra/launcher=joblib]
#   srl sweep -m env=t_maze method=recurrent priors.epochs=3 rl.reward.distance=path rl.episodes=2000 seed=0,1,2,3,4
# (the recurrent encoder for 3 of the thesis's 30 epochs: an epoch takes about 3 minutes on two cores).
# The same with state=srl_beside: DDPG sees the recurrent state with the early-fusion encoder's beside it.
# docs/results/memory_room.md: early fusion 0, 36, 16, 40, 45 hits with a target probe of 0.49 (the pose alone
# 0.50); the recurrent encoder 63, 72, 2, 20, 78 with a probe of 0.70-0.95: it remembers the cue, and DDPG on it
# mostly does not use that; with the early-fusion state beside it 0, 4, 21, 44, 8. The runs were made at the
# commits the page names (seeds 0-3 of the recurrent encoder run again with every stage reused).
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
