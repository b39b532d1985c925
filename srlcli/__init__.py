"""srl: state representation learning with robotic priors for mobile-robot navigation."""

__version__ = "0.1.0"

# The version of the numbers: bumped in the commit of any change that alters a run's numbers (a loss, a default,
# the order random numbers are drawn in, a kernel that rounds otherwise). Records carry it; `srl report` pools
# runs of different commits only where it is the same, and the bit-pinning tests hold their numbers per version.
# 1: the first records. 2: SAC's log-likelihood (and so its entropy and temperature) on actions normalised to
# [-1, 1], as the paper's target entropy -dim(A) means it; the DDPG and TD3 loops and the partner search are as at 1.
# Where the path distance's full margin closes the only passage between a room's start and target, the path options
# took the nearest reachable cell's value plus the straight line (a wrong field) until the path kept a narrower
# margin there (rl/reward.py:robot_paths); no shipped room is such a room (tests/test_rooms.py), so no record of
# theirs changed and the version stays 2.
NUMERICS_VERSION = 2
