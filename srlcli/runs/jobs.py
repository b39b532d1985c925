"""A sweep job described in its record: what it runs (room, state, encoder, seeds), how it departs from the
thesis's setting (its variant) and the headline numbers of its evaluation."""

from __future__ import annotations

from functools import cache
from typing import Any

from omegaconf import DictConfig, OmegaConf

from srlcli.config import compose_config
from srlcli.paths import conf_dir
from srlcli.runs.layout import learner_seed
from srlcli.schema import StateSource, SweepConfig


def describe_job(c: SweepConfig) -> dict[str, Any]:
    """What a sweep job's record says it is: room, target, state source, encoder, variant and seeds."""
    state = "gt" if c.state.source == StateSource.gt else c.priors.name
    return {"env": c.env.name, "target": c.env.target, "state": state,
            "encoder": c.encoder.name if state != "gt" else "", "online": bool(c.state.online.enabled),
            "variant": job_variant(c), "seed": c.seed, "rl_seed": learner_seed(c.seed, c.rl.seed),
            "task": c.env.gym is not None}


def job_variant(c: SweepConfig) -> str:
    """How the job departs from the thesis's state and reward: "reward_variation=eq3_5" (a learned state's
    encoder trained on another reading of Delta r), "standardized", "+target+previous_action",
    "beside=set3-early_fusion" (a second encoder's state beside the first),
    "collision=timeout", "shaping=1", "distance=path", "start_curriculum=150", "curriculum_gate=0.8",
    "episodes=500" (other than conf/rl/ddpg.yaml's 250), "sac" (rl=sac), TD3's keys ("critics=2 policy_delay=2
    target_noise=0.2" for rl=td3), "heading=sincos", "gt=cos_theta,sin_theta" (a task's
    ground truth in part), "velocity" ([s, s - s_prev]; "velocity*20" with its difference scaled), several of
    them joined by spaces, or ""; "srl_epochs=5" where the encoder trained for other epochs than its prior
    set's file says; "channels_last" for an encoder trained with encoder.channels_last."""
    reward, thesis = c.rl.reward, _thesis_learner()
    learned = c.state.source != StateSource.gt  # a ground-truth job has no prior set and no encoder (null)
    priors = c.priors if learned else None
    departures = (  # (departs, label), in the order they are named
        (learned and priors.reward_variation != "next", f"reward_variation={priors and priors.reward_variation}"),
        (c.state.standardize, "standardized"),
        (bool(c.state.append), "".join(f"+{x}" for x in c.state.append)),
        (bool(c.state.beside), f"beside={c.state.beside}"),
        (reward.collision != "thesis", f"collision={reward.collision}"),
        (bool(reward.shaping), f"shaping={reward.shaping:g}"),
        (reward.distance != "euclidean", f"distance={reward.distance}"),
        (bool(c.rl.start_curriculum), f"start_curriculum={c.rl.start_curriculum}"),
        (bool(c.rl.curriculum_gate), f"curriculum_gate={c.rl.curriculum_gate:g}"),
        (c.rl.episodes != thesis.episodes, f"episodes={c.rl.episodes}"),
        (c.rl.algorithm != thesis.algorithm, c.rl.algorithm),
        (c.rl.algorithm == "ddpg" and c.rl.critics != thesis.critics, f"critics={c.rl.critics}"),
        (c.rl.policy_delay != thesis.policy_delay, f"policy_delay={c.rl.policy_delay}"),
        (c.rl.target_noise != thesis.target_noise, f"target_noise={c.rl.target_noise:g}"),
        (c.state.heading != "angle", f"heading={c.state.heading}"),
        (c.state.source == StateSource.gt and c.state.ground_truth is not None,
         f"gt={','.join(c.state.ground_truth or [])}"),
        (c.state.velocity, "velocity" if c.state.velocity_scale == 1 else f"velocity*{c.state.velocity_scale:g}"),
        (c.state.velocity_lag != 1, f"velocity_lag={c.state.velocity_lag}"),
        (c.state.source != StateSource.gt and c.priors.epochs != _set_epochs(c.priors.name),
         f"srl_epochs={priors and priors.epochs}"),
        (learned and c.encoder.channels_last, "channels_last"),
    )
    return " ".join(label for departs, label in departures if departs)


@cache
def _thesis_learner() -> DictConfig:
    """conf/rl/ddpg.yaml, the thesis's DDPG: what a job's learner is told apart from."""
    return OmegaConf.load(conf_dir() / "rl" / "ddpg.yaml")


@cache
def _set_epochs(prior_set: str) -> int | None:
    """The epochs the shipped prior set trains for, as train-srl composes it (None for a set that is not a
    shipped file)."""
    if not (conf_dir() / "priors" / f"{prior_set}.yaml").exists():
        return None
    return int(compose_config("train_srl", [f"priors={prior_set}"]).priors.epochs)


def headline_metrics(metrics: dict[str, Any]) -> dict[str, Any]:
    """The numbers of the results table from evaluate's output."""
    out: dict[str, Any] = {}
    if "rl" in metrics:
        rl = metrics["rl"]
        out.update(hits_last100=rl["hits_last"], mean_reward_last100=rl["mean_reward_last"],
                   mean_reward_last10=rl.get("mean_reward_last10"),
                   solved_after=rl["solved_after_episode"], crash_optimum=rl["crash_optimum"]["detected"])
        if "evaluation" in rl:  # the deterministic policy after the last training episode
            out.update(eval_success=rl["evaluation"]["success"], eval_steps=rl["evaluation"]["mean_steps"])
    if "srl" in metrics:
        train = metrics["srl"]["train"]
        out.update({f"gtc_{k}": v for k, v in train["gtc"].items()},
                   knn_mse=train["knn_mse_xy"] if "knn_mse_xy" in train else train["knn_mse"])
        reference = train.get("knn_mse_xy_reference", train.get("knn_mse_reference"))
        if reference is not None:  # metrics of an SRL run evaluated before the reference existed have none
            out["knn_mse_reference"] = reference
        probe = train.get("target_probe")
        if probe:  # a room that draws its target per episode: what the state remembers of it
            out.update(target_probe=probe["accuracy"], target_probe_pose=probe["pose_accuracy"],
                       target_probe_chance=probe["chance"], target_probe_from_step=probe["from_step"])
    return out
