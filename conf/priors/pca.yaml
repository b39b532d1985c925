# The PCA baseline (SRL Zoo's baselines/pca.py): the first state_dim principal components of the raw flattened
# observations (camera / 255, then the lidar in metres), fitted on the training dataset; no gradient, no epochs
# (the fit is recorded as the last epoch). Trains encoder=pca only (method=pca picks both).
name: pca
description: "PCA of the raw observations (camera in [0, 1], lidar in m) (SRL Zoo)"
weights: {}
fit: pca
