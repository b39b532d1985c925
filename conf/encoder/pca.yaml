# The PCA baseline's encoder (method=pca): s = (x - mean) @ components^T on the raw flattened observation x
# (camera / 255, then the lidar in metres), mean and components fitted by priors=pca; no layers, no noise.
name: pca
arch: pca
output_noise_std: 0.0
