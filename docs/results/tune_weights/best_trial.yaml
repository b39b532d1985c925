trial: 12
objective: gtc_mean
value: 0.7577574881956418
direction: maximize
params:
  priors.lr: 0.0008522546667352762
  priors.weights.causality_continuous: 0.11957650585556232
  priors.weights.proportionality_continuous: 4.076720484133055
  priors.weights.repeatability_continuous: 2.230076980449851
  priors.weights.temporal_coherence_continuous: 0.10221171236429191
command: srl sweep env=small_square priors=set3 encoder=early_fusion priors.epochs=5
  priors.name=set3_tuned priors.lr=0.000852255 priors.weights.causality_continuous=0.119577
  priors.weights.proportionality_continuous=4.07672 priors.weights.repeatability_continuous=2.23008
  priors.weights.temporal_coherence_continuous=0.102212
