"""srl: state representation learning with robotic priors for mobile-robot navigation."""

__version__ = "0.1.0"

# The version of the numbers: bumped in the commit of any change that alters a run's numbers (a loss, a default,
# the order random numbers are drawn in, a kernel that rounds otherwise). Records carry it; `srl report` pools
# runs of different commits only where it is the same, and the bit-pinning tests hold their numbers per version.
NUMERICS_VERSION = 1
