# DDPG sees phi(o_t) from the frozen encoder of a train-srl run (eval mode, no grad, every step).
# The run is found from env/priors/encoder and the seed, like the stages before;
# encoder_path=<.../encoder.pt> names one explicitly.
source: srl
tag: ${priors.name}-${encoder.name}
encoder_run: ${srl_run:${priors.name},${encoder.name},${seed}}
