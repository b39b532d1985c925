# The learner setting this project recommends where the thesis's DDPG leaves a room unsolved on the ground
# truth (srl calibrate suggests it): not the thesis's method, and one setting for every room, not tuned per room
# or seed. `rl=recommended`; its evidence: docs/results/learners.md and docs/guide.md ("A learner for every room").
#   - Soft Actor-Critic at the paper's defaults (conf/rl/sac.yaml: two critics, entropy tuned towards -dim(A));
#   - eq. 4.3's form on the path distance (rl/reward.py: the step reward falls all along the way round walls);
#   - a collision charged as the time-out it cuts short (so crashing is never cheaper than searching);
#   - a gated reverse start curriculum (rl/curriculum.py) over the first 300 episodes (where the room draws its
#     target per episode, each of those episodes draws its target first and walks back from that one);
#   - 500 episodes, an evaluation (10 deterministic episodes from the room's start) every 50.
# The headline stays the thesis's: target hits in the last 100 episodes, the last 200 of which start at the
# room's own start whatever the curriculum did.
defaults:
  - sac
  - _self_

name: recommended
episodes: 500
start_curriculum: 300
curriculum_gate: 0.8
evaluation:
  every: 50
reward:
  collision: timeout
  distance: path
