"""DDPG (conf/rl/), the state it sees (conf/state/) and srl train-rl's schema, and their checks."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from omegaconf import MISSING

from srlcli.schema.checks import check, check_device, check_out_root, check_precision, check_run_name
from srlcli.schema.logger import LoggerConfig, validate_logger
from srlcli.schema.srl import EncoderConfig, PriorSetConfig, validate_encoder, validate_encoder_fits
from srlcli.schema.world import EnvConfig, RobotConfig, validate_env, validate_robot

ALGORITHMS = ("ddpg", "sac")  # rl.algorithm: the thesis's DDPG (with TD3's options) or Soft Actor-Critic
EVALUATION_STARTS = ("room", "random")  # rl.evaluation.starts
# The names a config may give; srlcli/rl/ uses them (state.APPENDABLE is keyed on them: tests/test_layout.py).
COLLISION_OPTIONS = ("thesis", "timeout")  # rl.reward.collision
HEADING_OPTIONS = ("angle", "sincos")  # state.heading (state=gt)
DISTANCE_OPTIONS = ("euclidean", "path")  # rl.reward.distance
APPENDABLE_NAMES = ("target", "previous_action")  # state.append
# A room's ground-truth state per state.heading, whose entries state.ground_truth may choose from
ROOM_GROUND_TRUTH = {"angle": ("x_r", "y_r", "theta_r", "x_t", "y_t"),
                     "sincos": ("x_r", "y_r", "cos_theta_r", "sin_theta_r", "x_t", "y_t")}


class StateSource(str, Enum):
    gt = "gt"  # ground truth (x_r, y_r, theta_r, x_t, y_t): the thesis's baseline
    srl = "srl"  # the encoder of a train-srl run


@dataclass
class DdpgNoiseConfig:
    """OU exploration noise of eq. 4.1, sigma decayed linearly over ``decay_episodes`` (4.2.1)."""

    theta: float = MISSING
    mu: float = MISSING
    dt: float = MISSING
    sigma_max: float = MISSING
    sigma_min: float = MISSING
    decay_episodes: int = MISSING


@dataclass
class RlRewardConfig:
    """What DDPG learns from beside eq. 4.3 (srlcli/rl/reward.py); the defaults are the thesis's reward."""

    collision: str = MISSING  # thesis: -r_t; timeout: -r_t plus the step rewards a time-out would still collect
    shaping: float = MISSING  # k of potential-based shaping with Phi = -k * distance to the target; 0: none
    distance: str = MISSING  # euclidean (eq. 4.3) or path: the step reward, time-out charge and shaping on the path


@dataclass
class EvaluationConfig:
    """Evaluation episodes: the deterministic policy, no noise, on a random stream of their own (training is
    unchanged), every ``every`` training episodes and after the last."""

    every: int = MISSING  # k > 0: also after every k-th training episode; 0: after the last one only
    episodes: int = MISSING  # per evaluation; 0: none
    starts: str = MISSING  # room: from the room's start; random: from free poses drawn on the evaluation stream


@dataclass
class DdpgConfig:
    """conf/rl/: DDPG's networks and hyperparameters (4.2.1), or another learner's (``algorithm``)."""

    name: str = MISSING
    algorithm: str = MISSING  # ddpg (TD3 through its options below) | sac (rl/sac.py; conf/rl/sac.yaml)
    # the learner's seed (its networks, exploration, replay draws, the env's episodes); None: the run's ``seed``,
    # which also picks the dataset and the encoder a learned state reads
    seed: int | None = MISSING
    episodes: int = MISSING
    hidden: list[int] = MISSING
    gamma: float = MISSING
    rho: float = MISSING  # Polyak: target <- rho * target + (1 - rho) * online
    batch_size: int = MISSING
    replay_size: int = MISSING
    lr_critic: float = MISSING
    lr_actor: float = MISSING
    updates_per_step: int = MISSING  # minibatch updates per env step, all taken when the episode ends
    # K > 0: a reverse start curriculum (rl/curriculum.py) over the first K episodes; 0: every episode starts at
    # the room's start, as in the thesis
    start_curriculum: int = MISSING
    # g > 0: the curriculum's start moves back a level (a tenth of the path) only once the last 10 episodes of
    # its level hit at a rate of at least g; 0: back by the episode number alone
    curriculum_gate: float = MISSING
    # TD3's changes (rl/ddpg.py; conf/rl/td3.yaml sets all three), off at the thesis's DDPG: 2 critics whose
    # smaller target value the critics learn from; the actor and the targets moved every d-th update; Gaussian
    # noise with this sigma (clipped at target_noise_clip), per unit of half the action range, on the target action
    critics: int = MISSING
    policy_delay: int = MISSING
    target_noise: float = MISSING
    target_noise_clip: float = MISSING
    # SAC's temperature (algorithm=sac): its learning rate, its initial value, the target entropy (None: -dim(A))
    lr_alpha: float = MISSING
    alpha_init: float = MISSING
    target_entropy: float | None = MISSING
    noise: DdpgNoiseConfig = field(default_factory=DdpgNoiseConfig)
    evaluation: EvaluationConfig = field(default_factory=EvaluationConfig)
    reward: RlRewardConfig = field(default_factory=RlRewardConfig)


@dataclass
class OnlineSrlConfig:
    """Algorithm 5: retrain the encoder during RL from an SRL memory filled by the RL episodes."""

    enabled: bool = False
    every: int = 50  # retrain after every N episodes
    memory: int = 30000  # SRL memory size (FIFO)
    epochs: int = 5  # epochs of each retraining, with the priors group's other settings
    init: str = "run"  # run: start from the train-srl run's encoder; random: from random weights


@dataclass
class StateConfig:
    """conf/state/: what DDPG sees as its state."""

    source: StateSource = MISSING  # conf/state/<name>.yaml
    tag: str = MISSING  # names the run folder
    encoder_run: str = ""  # state=srl: outputs/<env>/srl/<encoder_run>/encoder.pt
    encoder_path: str = ""  # state=srl: an explicit encoder.pt (wins over encoder_run)
    online: OnlineSrlConfig = field(default_factory=OnlineSrlConfig)
    # state=srl: DDPG sees (s - mean) / std, per dimension, with the mean and std of the encoder's states on its
    # own training data (states.npz); off: phi(o) as the thesis feeds it
    standardize: bool = False
    # extras after the state, from the env: "target" (x_t, y_t), "previous_action" (v, w); []: the state alone
    append: list[str] = field(default_factory=list)
    # state=srl: a second train-srl run of the same room whose state DDPG sees after this encoder's, named
    # without its seed (e.g. set3-early_fusion: outputs/<env>/srl/set3-early_fusion-seed<seed>/); "": none
    beside: str = ""
    # state=gt: the heading as the angle theta_r (the thesis's) or as (cos, sin), continuous at theta = +-pi
    heading: str = "angle"  # angle | sincos
    # DDPG sees [s_t, s_t - s_{t-1}] (zeros at an episode's start), as the thesis's pendulum (5.4.3); off: s_t
    velocity: bool = False
    # state.velocity: the difference times this (1: the thesis's s_t - s_{t-1}; 1 / dt: a rate per second, on
    # the scale of the state itself rather than one step's small change)
    velocity_scale: float = 1.0
    # state.velocity: the difference over this many steps, per step, (s_t - s_{t-k}) / k (1: the thesis's
    # s_t - s_{t-1}; more averages a learned state's frame-to-frame jitter out of a slow motion's difference)
    velocity_lag: int = 1
    # state=gt: which ground-truth entries DDPG sees (null: all of them, the baseline); in a gym task e.g. the
    # pendulum's [cos_theta, sin_theta] with state.velocity, the thesis's [s, s - s_prev] on exact positions; in a
    # room e.g. [x_r, y_r, theta_r], the pose without the target (conf/state/gt_pose.yaml)
    ground_truth: list[str] | None = None


@dataclass
class TrainRlConfig:
    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    rl: DdpgConfig = MISSING
    state: StateConfig = MISSING
    logger: LoggerConfig = MISSING  # the experiment tracker the episodes are reported to (no part of the run)
    seed: int = MISSING
    device: str = MISSING
    precision: str = MISSING  # the encoder at rollout and in online retraining: auto, fp32, bf16
    run: str = MISSING  # run folder name under outputs/<env>/rl/
    overwrite: bool = MISSING
    resume: bool = MISSING  # continue an interrupted run from its checkpoint
    checkpoint_every: int = MISSING  # episodes between checkpoints
    threads: int = MISSING  # torch CPU threads (0: torch's default); 1 is fastest for 2 x 256 networks
    out_root: str = MISSING


@dataclass
class LearnedStateRlConfig(TrainRlConfig):
    """A train-rl run on a learned state: the ground truth's keys and the train-srl run it reads (a ground-truth
    run's config has neither key: conf/state_needs/ adds them with this schema)."""
    priors: PriorSetConfig = MISSING  # which train-srl run, and online retraining's settings
    encoder: EncoderConfig = MISSING


def train_rl_schema(cfg: Any) -> type[TrainRlConfig]:
    """The schema of a train-rl config: with the prior set and encoder only where the state is learned."""
    return TrainRlConfig if str(cfg.state.source) in ("gt", str(StateSource.gt)) else LearnedStateRlConfig


def validate_ddpg(rl: DdpgConfig) -> None:
    """Raises ConfigError naming the first rl key outside its range."""
    noise = rl.noise
    for key in ("episodes", "batch_size", "replay_size", "updates_per_step"):
        check(getattr(rl, key) >= 1, f"rl.{key}", getattr(rl, key), "must be >= 1")
    check(len(rl.hidden) >= 1 and all(h >= 1 for h in rl.hidden), "rl.hidden", list(rl.hidden),
          "need at least one layer, each >= 1")
    check(0 <= rl.gamma <= 1, "rl.gamma", rl.gamma, "must be in [0, 1]")
    check(0 <= rl.rho < 1, "rl.rho", rl.rho, "must be in [0, 1)")
    check(rl.lr_critic > 0, "rl.lr_critic", rl.lr_critic, "must be > 0")
    check(rl.lr_actor > 0, "rl.lr_actor", rl.lr_actor, "must be > 0")
    check(rl.algorithm in ALGORITHMS, "rl.algorithm", rl.algorithm, f"must be one of {', '.join(ALGORITHMS)}")
    check(rl.seed is None or rl.seed >= 0, "rl.seed", rl.seed, "must be >= 0, or null for the run's seed")
    if rl.algorithm == "sac":
        check(math.isfinite(rl.lr_alpha) and rl.lr_alpha > 0, "rl.lr_alpha", rl.lr_alpha, "must be > 0")
        check(math.isfinite(rl.alpha_init) and rl.alpha_init > 0, "rl.alpha_init", rl.alpha_init, "must be > 0")
        check(rl.target_entropy is None or math.isfinite(rl.target_entropy), "rl.target_entropy",
              rl.target_entropy, "must be a finite number, or null for -dim(A)")
        check(rl.critics == 2 and rl.policy_delay == 1 and rl.target_noise == 0, "rl.critics", rl.critics,
              "SAC has two critics, no policy delay and no target noise: leave TD3's keys to rl=td3")
    ev = rl.evaluation
    check(ev.every >= 0, "rl.evaluation.every", ev.every, "must be >= 0 (0: after the last episode only)")
    check(ev.episodes >= 0, "rl.evaluation.episodes", ev.episodes, "must be >= 0 (0: no evaluation)")
    check(ev.starts in EVALUATION_STARTS, "rl.evaluation.starts", ev.starts,
          f"must be one of {', '.join(EVALUATION_STARTS)}")
    check(rl.critics in (1, 2), "rl.critics", rl.critics, "must be 1 (DDPG) or 2 (TD3's clipped double Q)")
    check(rl.policy_delay >= 1, "rl.policy_delay", rl.policy_delay, "must be >= 1 (1: the actor steps every update)")
    check(math.isfinite(rl.target_noise) and rl.target_noise >= 0, "rl.target_noise", rl.target_noise,
          "must be >= 0 (0: no target policy smoothing)")
    check(math.isfinite(rl.target_noise_clip) and rl.target_noise_clip >= 0, "rl.target_noise_clip",
          rl.target_noise_clip, "must be >= 0")
    check(noise.theta >= 0, "rl.noise.theta", noise.theta, "must be >= 0")
    check(noise.dt > 0, "rl.noise.dt", noise.dt, "must be > 0")
    check(0 <= noise.sigma_min, "rl.noise.sigma_min", noise.sigma_min, "must be >= 0")
    check(noise.sigma_max >= noise.sigma_min, "rl.noise.sigma_max", noise.sigma_max,
          f"must be >= rl.noise.sigma_min={noise.sigma_min}")
    check(noise.decay_episodes >= 1, "rl.noise.decay_episodes", noise.decay_episodes, "must be >= 1")
    check(rl.reward.collision in COLLISION_OPTIONS, "rl.reward.collision", rl.reward.collision,
          "must be thesis (-r_t, eq. 4.3) or timeout (at least what a time-out from there collects)")
    check(rl.reward.shaping >= 0, "rl.reward.shaping", rl.reward.shaping, "must be >= 0 (0: no shaping)")
    check(rl.reward.distance in DISTANCE_OPTIONS, "rl.reward.distance", rl.reward.distance,
          "must be euclidean (the straight line to the target) or path (the shortest way around walls)")
    own = min(100, math.ceil(rl.episodes / 2))  # the episodes hits are counted over keep the room's own start
    check(0 <= rl.start_curriculum <= rl.episodes - own, "rl.start_curriculum", rl.start_curriculum,
          f"must be in [0, {rl.episodes - own}]: the last {own} of rl.episodes={rl.episodes}, where hits are "
          "counted, start at the room's own start")
    check(0 <= rl.curriculum_gate <= 1, "rl.curriculum_gate", rl.curriculum_gate,
          "must be a hit rate in [0, 1] (0: the curriculum moves back by the episode number)")
    check(not rl.curriculum_gate or rl.start_curriculum, "rl.curriculum_gate", rl.curriculum_gate,
          "gates a start curriculum: set rl.start_curriculum=<episodes> too, or leave it at 0")


def validate_state(state: StateConfig) -> None:
    """Raises ConfigError naming the first state key outside its range or not fitting the state source."""
    online = state.online
    for extra in state.append:
        check(extra in APPENDABLE_NAMES, "state.append", list(state.append),
              f"each one of {', '.join(APPENDABLE_NAMES)}")
    check(len(set(state.append)) == len(state.append), "state.append", list(state.append), "each once")
    check(not (state.source == StateSource.gt and "target" in state.append), "state.append",
          list(state.append), "the ground-truth state already holds the target")
    check(state.heading in HEADING_OPTIONS, "state.heading", state.heading,
          "must be angle (theta_r, the thesis's) or sincos (cos and sin of theta_r)")
    check(state.source == StateSource.gt or state.heading == "angle", "state.heading", state.heading,
          "only for state=gt (a learned state has no heading to encode)")
    check(math.isfinite(state.velocity_scale) and state.velocity_scale > 0, "state.velocity_scale",
          state.velocity_scale, "must be a finite number > 0 (1: the thesis's s_t - s_{t-1})")
    check(state.velocity or state.velocity_scale == 1, "state.velocity_scale", state.velocity_scale,
          "scales [s, s - s_prev]'s difference: set state.velocity=true too, or leave it at 1")
    check(isinstance(state.velocity_lag, int) and state.velocity_lag >= 1, "state.velocity_lag",
          state.velocity_lag, "must be a whole number of steps >= 1 (1: the thesis's s_t - s_{t-1})")
    check(state.velocity or state.velocity_lag == 1, "state.velocity_lag", state.velocity_lag,
          "spans [s, s - s_prev]'s difference: set state.velocity=true too, or leave it at 1")
    if state.ground_truth is not None:
        check(state.source == StateSource.gt, "state.ground_truth", list(state.ground_truth),
              "only for state=gt (it picks entries of the ground truth)")
    if state.standardize:
        check(state.source == StateSource.srl, "state.standardize", True, "needs state=srl (an encoder)")
        check(not online.enabled, "state.standardize", True,
              "not with online retraining (the training states' statistics go stale); use state=srl")
    if state.beside:
        check(state.source == StateSource.srl, "state.beside", state.beside, "needs state=srl (an encoder)")
        check("/" not in state.beside and not state.beside.startswith("."), "state.beside", state.beside,
              "name a train-srl run of the room without its seed (e.g. set3-early_fusion)")
        check(not state.beside.rsplit("-", 1)[-1].startswith("seed"), "state.beside", state.beside,
              "name it without its -seed<n>: the run of the same seed is read")
        check(not online.enabled, "state.beside", state.beside,
              "not with online retraining (it retrains one encoder); leave state.beside empty")
        check(not state.standardize, "state.beside", state.beside,
              "not with state.standardize (its statistics are one encoder's); leave one of them off")
    if online.enabled:
        check(state.source == StateSource.srl, "state.online.enabled", True, "needs state=srl (an encoder)")
        check(online.every >= 1, "state.online.every", online.every, "must be >= 1")
        check(online.memory >= 2, "state.online.memory", online.memory, "must be >= 2")
        check(online.epochs >= 1, "state.online.epochs", online.epochs, "must be >= 1")
        check(online.init in ("run", "random"), "state.online.init", online.init, "use run or random")


def _validate_task_options(cfg: TrainRlConfig) -> None:
    """A gym task has no room: the options made of the room's geometry are refused there."""
    task = f"task '{cfg.env.name}'"
    reward = cfg.rl.reward
    check(reward.collision == "thesis" and not reward.shaping and reward.distance == "euclidean", "rl.reward",
          f"collision={reward.collision} shaping={reward.shaping:g} distance={reward.distance}",
          f"{task} learns from its own reward: leave rl.reward at its defaults")
    check(cfg.rl.start_curriculum == 0, "rl.start_curriculum", cfg.rl.start_curriculum,
          f"{task} starts where Gymnasium puts it: use 0")
    check(cfg.state.heading == "angle", "state.heading", cfg.state.heading,
          f"{task}'s ground truth is its own observation: use angle (the default)")
    check("target" not in cfg.state.append, "state.append", list(cfg.state.append), f"{task} has no target")
    if cfg.state.ground_truth is not None:
        _check_ground_truth(list(cfg.state.ground_truth), list(cfg.env.gym.ground_truth), f"{task}'s")
    check(not cfg.state.online.enabled, "state.online.enabled", True, f"not built for {task} yet: use state=srl")


def _check_ground_truth(chosen: list[str], names: list[str], whose: str, note: str = "") -> None:
    """state.ground_truth must name distinct entries of ``names``, at least one."""
    check(len(chosen) >= 1 and len(set(chosen)) == len(chosen) and set(chosen) <= set(names), "state.ground_truth",
          chosen, f"distinct names among {whose} {', '.join(names)}{note}, at least one")


def check_learner_seed(source: StateSource, seed: int, rl_seed: int | None) -> None:
    """A learner seed of its own is for a learned state (several learner runs on one encoder): a ground-truth
    run has no encoder, its seed is the learner's."""
    check(source != StateSource.gt or rl_seed is None or rl_seed == seed, "rl.seed", rl_seed,
          "a ground-truth run has no encoder, so its seed is the learner's: sweep seed=... instead (rl.seed=null)")


def validate_train_rl(cfg: TrainRlConfig) -> None:
    """Raises ConfigError naming the first train-rl key outside its range."""
    check_out_root(cfg.out_root)
    validate_robot(cfg.robot)
    validate_env(cfg.env, cfg.robot)
    learned = isinstance(cfg, LearnedStateRlConfig)
    check(learned == (cfg.state.source != StateSource.gt), "state", cfg.state.source.value,
          "a learned state names its train-srl run (priors=... encoder=...), a ground-truth one none")
    if learned:
        validate_encoder(cfg.encoder, cfg.env)
    validate_ddpg(cfg.rl)
    validate_state(cfg.state)
    if cfg.env.gym is not None:
        _validate_task_options(cfg)
    elif cfg.state.ground_truth is not None:
        _check_ground_truth(list(cfg.state.ground_truth), list(ROOM_GROUND_TRUTH[cfg.state.heading]),
                            "the room's", f" (state.heading={cfg.state.heading})")
    if cfg.state.source == StateSource.srl:
        validate_encoder_fits(cfg.encoder, cfg.env)
    check(cfg.seed >= 0, "seed", cfg.seed, "must be >= 0")
    check_learner_seed(cfg.state.source, cfg.seed, cfg.rl.seed)
    check(cfg.checkpoint_every >= 1, "checkpoint_every", cfg.checkpoint_every, "must be >= 1")
    check(cfg.threads >= 0, "threads", cfg.threads, "must be >= 0 (0: torch's default)")
    check_run_name(cfg.run)
    check_device(cfg.device)
    check_precision(cfg.precision)
    validate_logger(cfg.logger)
