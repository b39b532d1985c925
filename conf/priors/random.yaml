# The floor: the configured encoder at its random initialisation from the seed, never trained (the fit is
# recorded as the last epoch, with no loss).
name: random
description: "random: the encoder as initialised with the seed, never trained (a floor)"
weights: {}
fit: random
