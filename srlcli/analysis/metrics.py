"""Metrics of RL runs and learned representations (thesis 3.3.1, 5, appendix E; KNN-MSE as in SRL Zoo).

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
from srlcli.schema import OUTCOMES as STEP_OUTCOMES

GROUND_TRUTH = ("x", "y", "theta")
OUTCOMES = STEP_OUTCOMES[1:]  # how an episode ends: all but "running"


def rl_metrics(episodes: pd.DataFrame, last: int = 100, window: int = 10, rate: float = 0.9,
               crash_baseline_steps: float | None = None) -> dict[str, Any]:
    """Target hits and mean rewards over the ``last`` episodes (and the mean reward of the last ``window``, the
    gym tasks' measure), outcome counts, and ``solved_after``: the first episode after which the
    ``window``-episode hit rate stays at or above ``rate`` to the end (None if it never does)."""
    tail = episodes.tail(last)
    hit = (episodes["outcome"] == "target").to_numpy(float)
    solved_after = None
    if len(hit) >= window:
        rates = np.convolve(hit, np.ones(window) / window, mode="valid")  # rates[i]: episodes i+1..i+window
        below = np.flatnonzero(rates < rate - 1e-12)
        first_good = 0 if len(below) == 0 else int(below[-1]) + 1
        if first_good < len(rates):
            solved_after = int(episodes["episode"].iloc[first_good + window - 1])
    counts = episodes["outcome"].value_counts()
    return {"episodes": int(len(episodes)), "last": int(len(tail)),
            "hits_last": int((tail["outcome"] == "target").sum()),
            "mean_reward_last": float(tail["reward"].mean()),
            "mean_reward_last10": float(episodes.tail(window)["reward"].mean()),
            "mean_terminal_reward_last": float(tail["terminal_reward"].mean()),
            "solved_after_episode": solved_after,
            # wrong_target only where a room has it
            "outcomes": {o: int(counts.get(o, 0)) for o in OUTCOMES if o != "wrong_target" or o in counts},
            "crash_optimum": crash_optimum(episodes, baseline_steps=crash_baseline_steps)}


CRASH_WINDOW, CRASH_SHARE, CRASH_LENGTH = 50, 0.8, 0.5


def crash_optimum(episodes: pd.DataFrame, window: int = CRASH_WINDOW, share: float = CRASH_SHARE,
                  length: float = CRASH_LENGTH, baseline_steps: float | None = None) -> dict[str, Any]:
    """Whether DDPG learned to crash: in the last ``window`` episodes at least ``share`` end in a collision
    and they last at most ``length`` times as long as the first ``window`` (eq. 4.3 makes an early collision,
    -r_t, cheaper than a long search, so a room whose target is far along a path invites it). A run shorter
    than two windows uses half its episodes for each.

    ``baseline_steps`` replaces the first episodes' length where those did not start at the room's start (a
    start curriculum's first episodes begin next to the target, so they are short by design): the steps the
    shortest path from the room's start takes at full speed (``rl.curriculum.shortest_drive_steps``), which a
    crash at most half as long cuts short of any way to the target. Returns the verdict and the numbers behind
    it: ``baseline`` names which of the two it compared with."""
    n = min(window, len(episodes) // 2)
    if n < 1:
        return {"detected": False, "window": 0, "collisions_last": 0, "mean_steps_first": None,
                "mean_steps_last": None, "baseline": None, "baseline_steps": None}
    first, last = episodes.head(n), episodes.tail(n)
    collisions = int((last["outcome"] == "collision").sum())
    steps_first, steps_last = float(first["steps"].mean()), float(last["steps"].mean())
    baseline = "shortest path" if baseline_steps is not None else "first episodes"
    reference = float(baseline_steps) if baseline_steps is not None else steps_first
    detected = collisions >= share * n and steps_last <= length * reference
    return {"detected": bool(detected), "window": int(n), "collisions_last": collisions,
            "mean_steps_first": steps_first, "mean_steps_last": steps_last, "baseline": baseline,
            "baseline_steps": reference}


def crash_warning(c: dict[str, Any]) -> str:
    """One line naming a detected crash optimum (empty when there is none)."""
    if not c["detected"]:
        return ""
    against = (f"the shortest path from the start takes {c['baseline_steps']:.0f}"
               if c.get("baseline") == "shortest path" else f"the first {c['window']}: {c['mean_steps_first']:.0f}")
    return (f"the policy learned to crash: {c['collisions_last']} of the last {c['window']} episodes ended in a "
            f"collision after {c['mean_steps_last']:.0f} steps on average ({against}); with eq. 4.3's reward an "
            "early collision is cheaper than a long search: try other seeds, or a room whose target is nearer "
            "along the path")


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
