# DDPG as in thesis 4.2.1: actor and critic 2 x 256 ReLU, Polyak 0.995, one minibatch update per step
# taken (all at the end of the episode), OU noise theta 0.35 with sigma 0.15 -> 0.02 over 250 episodes.
name: ddpg
algorithm: ddpg       # ddpg (TD3 through the keys below) | sac (conf/rl/sac.yaml)
seed: null            # the learner's seed; null: the run's seed (which also picks the dataset and encoder)
episodes: 250
hidden: [256, 256]
gamma: 0.99
rho: 0.995
batch_size: 64
replay_size: 5000
lr_critic: 1.0e-3
lr_actor: 1.0e-4
updates_per_step: 1
start_curriculum: 0   # K > 0: the first K episodes start near the target, moving back along the path (rl/curriculum.py)
curriculum_gate: 0.0  # g > 0: the start moves back a tenth of the path once its last 10 episodes hit at rate >= g
# TD3's changes (Fujimoto et al. 2018), off here; conf/rl/td3.yaml sets them: `rl=td3`
critics: 1            # 2: two critics, the smaller target value is what both learn from (clipped double Q)
policy_delay: 1       # d > 1: the actor and the target networks move once every d critic updates
target_noise: 0.0     # sigma > 0: Gaussian noise on the target action, per unit of half the action range
target_noise_clip: 0.5
# SAC's temperature (algorithm: sac): learning rate, initial value, target entropy (null: -dim(A))
lr_alpha: 3.0e-4
alpha_init: 1.0
target_entropy: null
noise:
  theta: 0.35
  mu: 0.0
  dt: 1.0
  sigma_max: 0.15
  sigma_min: 0.02
  decay_episodes: ${rl.episodes}
# Evaluation episodes: the deterministic policy, without noise, on a random stream of their own (training is
# unchanged), every `every` training episodes and after the last; their success rate and steps go to
# evaluation.csv and the run's metrics.
evaluation:
  every: 0            # k > 0: also after every k-th training episode; 0: after the last one only
  episodes: 10        # per evaluation; 0: none
  starts: room        # room: the room's start | random: free poses drawn on the evaluation stream
# What DDPG learns from; the env, the episode rewards, the hits and the SRL data keep eq. 4.3 (rl/reward.py).
reward:
  collision: thesis   # thesis: -r_t; timeout: -r_t plus the step rewards a time-out from there would collect
  shaping: 0.0        # k > 0: potential-based shaping, Phi = -k * distance to the target (policy-invariant)
  distance: euclidean # euclidean (eq. 4.3) | path: step reward, time-out charge and shaping on the shortest path
