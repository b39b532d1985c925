"""How well a learned state matches the ground truth (used for evaluation only, never for training)."""

from __future__ import annotations

import numpy as np
from sklearn.decomposition import PCA


def pearson_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Returns the [a_dims, b_dims] Pearson correlations between the columns of a [N, p] and b [N, q].

    A constant column correlates 0 with everything.
    """
    a = a - a.mean(axis=0)
    b = b - b.mean(axis=0)
    norm = np.outer(np.linalg.norm(a, axis=0), np.linalg.norm(b, axis=0))
    with np.errstate(invalid="ignore", divide="ignore"):
        r = (a.T @ b) / norm
    return np.nan_to_num(r)


def principal_components(states: np.ndarray, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Returns (the states projected on their first n principal components [N, n], explained variance ratios)."""
    n = min(n or states.shape[1], states.shape[1])
    pca = PCA(n_components=n).fit(states)
    return pca.transform(states), pca.explained_variance_ratio_


def ground_truth_correlation(states: np.ndarray, pose: np.ndarray,
                             names: tuple[str, ...] = ("x", "y", "theta")) -> dict[str, dict[str, float]]:
    """Returns, for x, y and theta (or a gym task's ground-truth ``names``), the max |Pearson r| over state
    dimensions ("state") and over principal components ("pc"), the quantities behind tables E.1-E.4."""
    pcs, _ = principal_components(states.astype(np.float64))
    result = {}
    for i, name in enumerate(names):
        gt = pose[:, i : i + 1].astype(np.float64)
        result[name] = {"state": float(np.abs(pearson_matrix(states.astype(np.float64), gt)).max()),
                        "pc": float(np.abs(pearson_matrix(pcs, gt)).max())}
    return result
