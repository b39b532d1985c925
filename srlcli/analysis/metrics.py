"""Metrics of learned representations (thesis 3.3.1, 5, appendix E; KNN-MSE as in SRL Zoo); an RL run's own
(target hits, the crash optimum) are in analysis/outcomes.py, which needs no scikit-learn.

Pure functions on arrays and tables: the evaluate stage reads the artefacts and writes what these return.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import r2_score
from sklearn.model_selection import GroupKFold, cross_val_predict
from sklearn.neighbors import KNeighborsRegressor, NearestNeighbors
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from srlcli.analysis.representation import pearson_matrix, principal_components
from srlcli.data.episodes import steps_in_episode

GROUND_TRUTH = ("x", "y", "theta")


def pc_correlation(states: np.ndarray, pose: np.ndarray, n_pcs: int = 4,
                   names: tuple[str, ...] = GROUND_TRUTH) -> pd.DataFrame:
    """Tables E.1-E.4: Pearson r of the ground truth (rows x, y, theta, or a gym task's ``names``) with
    principal components 1..n."""
    pcs, _ = principal_components(states.astype(np.float64), n_pcs)
    r = pearson_matrix(pose[:, :len(names)].astype(np.float64), pcs)
    return pd.DataFrame(r, index=list(names), columns=[f"PC{i + 1}" for i in range(pcs.shape[1])])


def explained_variance(states: np.ndarray) -> np.ndarray:
    """The explained variance ratio of each principal component of the states."""
    return principal_components(states.astype(np.float64))[1]


def gtc(states: np.ndarray, pose: np.ndarray, names: tuple[str, ...] = GROUND_TRUTH) -> dict[str, float]:
    """Ground-truth correlation: for each of x, y, theta (or a gym task's ground-truth ``names``) the max
    |Pearson r| over the state dimensions (the state-versus-ground-truth block only), and their mean."""
    r = np.abs(pearson_matrix(pose[:, :len(names)].astype(np.float64), states.astype(np.float64)))
    per_dim = {name: float(r[i].max()) for i, name in enumerate(names)}
    return {**per_dim, "mean": float(np.mean(list(per_dim.values())))}


def _neighbours(states: np.ndarray, k: int, samples: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(query indices [m], their k nearest neighbours in state space [m, k], self excluded)."""
    n = len(states)
    if n <= k:
        raise ValueError(f"need more than k={k} samples for neighbours, got {n}")
    rng = np.random.default_rng(seed)
    query = rng.choice(n, size=min(samples, n), replace=False)
    nn = NearestNeighbors(n_neighbors=k + 1).fit(states)
    _, index = nn.kneighbors(states[query])
    # drop each query itself (the first neighbour at distance 0; with duplicates it may not be first)
    out = np.array([[j for j in row if j != q][:k] for q, row in zip(query, index, strict=True)])
    return query, out


def knn_mse(states: np.ndarray, ground_truth: np.ndarray, k: int = 5, samples: int = 2000, seed: int = 0) -> float:
    """KNN-MSE (SRL Zoo): for ``samples`` random samples, the mean squared ground-truth distance to their k
    nearest neighbours in state space. 0 when state-space neighbours are ground-truth neighbours."""
    query, nbrs = _neighbours(states.astype(np.float64), k, samples, seed)
    gt = ground_truth.astype(np.float64)
    return float(np.mean(np.sum((gt[nbrs] - gt[query][:, None, :]) ** 2, axis=-1)))


def previous_action_r2(states: np.ndarray, action: np.ndarray, episode: np.ndarray, k: int = 10,
                       folds: int = 5) -> float | None:
    """How much of the agent's previous action a_{t-1} the state s_t holds: the R^2 (averaged over the action's
    dimensions) of a k-nearest-neighbour regression of a_{t-1} from s_t, out of sample (``folds``-fold, in the
    dataset's order), over the samples whose previous step is in the same episode. Near 0 for a state made of
    the world alone under random exploration; high where the observation shows the last action (the
    pendulum's frame draws its torque). None with too few samples."""
    follows = np.flatnonzero(episode[1:] == episode[:-1]) + 1
    if len(follows) < folds * (k + 1):
        return None
    x, y = states[follows].astype(np.float64), action[follows - 1].astype(np.float64).reshape(len(follows), -1)
    predicted = cross_val_predict(KNeighborsRegressor(n_neighbors=k), x, y, cv=folds)
    return float(r2_score(y, predicted))


def _probe_accuracy(x: np.ndarray, label: np.ndarray, episode: np.ndarray, folds: int) -> float:
    """Out-of-sample accuracy of a logistic regression (on standardised inputs) predicting ``label`` from ``x``,
    ``folds``-fold with every episode's samples in one fold."""
    model = make_pipeline(StandardScaler(), LogisticRegression(max_iter=1000))
    predicted = cross_val_predict(model, x.astype(np.float64), label, groups=episode, cv=GroupKFold(folds))
    return float(np.mean(predicted == label))


def target_probe(states: np.ndarray, pose: np.ndarray, target: np.ndarray, episode: np.ndarray,
                 after: int = 0, folds: int = 5) -> dict[str, Any] | None:
    """What the state remembers of the episode's active target, in a room that draws it per episode: the
    accuracy of a linear probe (logistic regression) reading the target from s_t, out of sample with whole
    episodes held out, over the samples from step ``after`` of their episode on (after a cue that names the
    target is gone). Beside it ``pose_accuracy``, the same probe on the robot's pose (x, y, cos theta,
    sin theta): what the position alone tells of the target in this data, and ``chance``, the most common
    target's share. A state that remembers the cue beats both; one that does not stays at the pose's level.
    None with a single target or too few episodes."""
    _, label = np.unique(np.asarray(target, np.float64), axis=0, return_inverse=True)
    label = label.ravel()
    keep = steps_in_episode(np.r_[episode[1:] != episode[:-1], True]) >= after
    if len(np.unique(label[keep])) < 2 or len(np.unique(episode[keep])) < folds:
        return None
    label, groups = label[keep], episode[keep]
    theta = pose[keep, 2]
    where = np.column_stack([pose[keep, 0], pose[keep, 1], np.cos(theta), np.sin(theta)])
    return {"samples": int(keep.sum()), "from_step": int(after),
            "accuracy": _probe_accuracy(states[keep], label, groups, folds),
            "pose_accuracy": _probe_accuracy(where, label, groups, folds),
            "chance": float(np.bincount(label).max() / len(label))}


def reward_smoothness(states: np.ndarray, reward: np.ndarray, k: int = 5, samples: int = 2000,
                      seed: int = 0) -> np.ndarray:
    """|r_i - r_j| for each query sample i and each of its k state-space neighbours j, [samples * k]: small
    everywhere for a representation on which reward varies smoothly."""
    query, nbrs = _neighbours(states.astype(np.float64), k, samples, seed)
    return np.abs(reward[nbrs] - reward[query][:, None]).ravel()


def near_wall(lidar: np.ndarray, within_m: float) -> np.ndarray:
    """Mask of the samples whose closest lidar reading is below ``within_m`` (the near-wall subset, 5.20);
    none without a lidar (a gym task)."""
    if lidar.shape[1] == 0:
        return np.zeros(len(lidar), bool)
    return lidar.min(axis=1) < within_m


def representation_metrics(states: np.ndarray, pose: np.ndarray, reward: np.ndarray, k: int = 5,
                           samples: int = 2000, seed: int = 0, names: tuple[str, ...] = GROUND_TRUTH,
                           action: np.ndarray | None = None, episode: np.ndarray | None = None) -> dict[str, Any]:
    """Every representation number of one state set: explained variance, PC correlations, GTC, KNN-MSE
    and the mean reward difference between state-space neighbours; with ``action`` and ``episode``, how much
    of the previous action the state holds (``previous_action_r2``). KNN-MSE is on (x, y) in a room
    (``knn_mse_xy``) and on the whole ground truth ``names`` of a gym task (``knn_mse``); ``*_reference`` is the
    KNN-MSE of that ground truth used as the state: the floor a perfect state reaches on these samples."""
    room = tuple(names) == GROUND_TRUTH
    truth = pose[:, :2] if room else pose[:, :len(names)]
    key = "knn_mse_xy" if room else "knn_mse"
    # The reference (SRL Zoo's ground-truth row): the ground truth as its own state, its neighbours found in it.
    knn = {key: knn_mse(states, truth, k, samples, seed), f"{key}_reference": knn_mse(truth, truth, k, samples, seed)}
    return {"samples": int(len(states)), "explained_variance": explained_variance(states).tolist(),
            "pc_correlation": pc_correlation(states, pose, names=tuple(names)).to_dict(orient="index"),
            "gtc": gtc(states, pose, tuple(names)), **knn,
            "neighbour_reward_difference": float(reward_smoothness(states, reward, k, samples, seed).mean()),
            **({} if action is None or episode is None else
               {"previous_action_r2": previous_action_r2(states, action, episode)})}
