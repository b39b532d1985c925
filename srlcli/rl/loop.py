"""The train-rl episode loop (algorithm 5 with DDPG): act with OU noise, store, update at episode end; with
``rl.algorithm=sac`` the same loop acts by sampling SAC's policy instead.

Every ``rl.evaluation.every`` episodes and after the last, evaluation episodes play the deterministic policy
without noise on random streams of their own (the env's, for its sensor noise and target draws, and one for
random starts), so that the training episodes are the same with or without them. Everything the loop changes
lives on ``RlLoop`` and goes into ``state_dict``, so a run restored from a checkpoint continues exactly as the
uninterrupted run would have.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from srlcli.errors import SrlError
from srlcli.noise import OrnsteinUhlenbeckNoise
from srlcli.rl.curriculum import StartCurriculum
from srlcli.rl.ddpg import DDPG, ReplayMemory, linear_sigma
from srlcli.rl.online import SrlMemory, retrain_encoder
from srlcli.rl.reward import RewardForLearning, needs_paths, robot_paths
from srlcli.rl.sac import SAC
from srlcli.rl.state import StateProvider
from srlcli.schema import OUTCOMES, DdpgConfig, OnlineSrlConfig, PriorSetConfig
from srlcli.sim.env import NavigationEnv
from srlcli.sim.geodesic import PathDistance
from srlcli.sim.gym_task import PixelTask

TRAJECTORY_FIELDS = ("episode", "step", "pose", "target", "q", "action", "reward")  # target: the active one, [2]


class RlDivergedError(SrlError):
    """DDPG diverged: a loss or an action turned NaN or infinite; names which, and when."""


@dataclass
class EpisodeLog:
    episode: int  # 1-based
    steps: int
    reward: float  # cumulative
    terminal_reward: float  # the last step's reward: +r_t at the target, -r_t on a collision
    outcome: str  # collision | target | timeout
    sigma: float
    critic_loss: float  # mean over the episode's updates (NaN before the replay holds a batch)
    actor_loss: float
    seconds: float
    srl_retrained: bool  # online SRL retrained the encoder after this episode
    alpha: float | None = None  # SAC's temperature after the episode's updates (None for DDPG: no column)

    def row(self) -> dict[str, Any]:
        return {k: v for k, v in asdict(self).items() if not (k == "alpha" and v is None)}

    def metrics(self) -> dict[str, float]:
        """Returns the episode as numbers, for a tracker: row()'s columns but the episode (the step), the outcome
        as its dataset code (schema.OUTCOMES: 1 collision, 2 target, 3 timeout, 4 wrong_target) and target_hit
        (1 at the target, else 0)."""
        numbers = {k: float(v) for k, v in self.row().items() if k not in ("episode", "outcome")}
        return numbers | {"outcome": float(OUTCOMES.index(self.outcome)), "target_hit": float(self.outcome == "target")}


@dataclass
class EvaluationLog:
    """One evaluation: its episodes played by the deterministic policy after training episode ``after``."""

    after: int  # the training episodes done before it
    episodes: int
    success: float  # the share of its episodes that reached the target
    mean_steps: float
    mean_reward: float
    outcomes: str  # each episode's outcome, in order, space-separated

    def row(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class OnlineSrl:
    """Algorithm 5's parts: the encoder being retrained, its memory, and the priors to train it with."""

    config: OnlineSrlConfig
    encoder: nn.Module
    memory: SrlMemory
    priors: PriorSetConfig
    sequence_length: int = 0  # L of a recurrent encoder's retraining
    stream_dtype: torch.dtype | None = None  # the precision retraining runs the conv streams in (None: float32)


class RlLoop:
    """DDPG in one room on one state source; ``run_episode`` plays and learns one episode."""

    def __init__(self, env: NavigationEnv | PixelTask, state: StateProvider, state_dim: int,
                 rl: DdpgConfig, seed: int, device: torch.device, online: OnlineSrl | None = None,
                 paths: PathDistance | None = None):
        """``paths``: the room's ``robot_paths`` where the caller has them already (made here when an option
        needs them otherwise)."""
        self.env, self.state, self.rl, self.seed, self.device, self.online = env, state, rl, seed, device, online
        low, high = env.action_space.low.astype(np.float64), env.action_space.high.astype(np.float64)
        task = env.room.gym is not None
        if rl.algorithm == "sac":
            self.agent: DDPG | SAC = SAC(state_dim, rl.hidden, low, high, rl.gamma, rl.rho, rl.lr_critic, rl.lr_actor,
                                         rl.lr_alpha, rl.alpha_init, rl.target_entropy, device)
        else:
            self.agent = DDPG(state_dim, rl.hidden, low, high, rl.gamma, rl.rho, rl.lr_critic, rl.lr_actor, device,
                              heads="box" if task else "navigation", critics=rl.critics,
                              policy_delay=rl.policy_delay, target_noise=rl.target_noise,
                              target_noise_clip=rl.target_noise_clip)
        self.samples = isinstance(self.agent, SAC)  # exploration by the policy's own sampling, not OU noise
        self.replay = ReplayMemory(rl.replay_size, state_dim, len(low))
        self.learning_reward = self.curriculum = None  # a gym task's DDPG learns from the task's own reward
        self.paths: PathDistance | None = None  # the room's robot_paths, where an option needs them
        if not task:
            clearance = env.robot_cfg.collision_distance_m
            # one path field for the path rewards and the start curriculum, where either is on
            if needs_paths(rl):
                self.paths = paths if paths is not None else robot_paths(env.room, clearance)
            self.learning_reward = RewardForLearning(rl.reward, env.room, rl.gamma, clearance, self.paths)
            self.curriculum = StartCurriculum(env.room, rl.start_curriculum, self.paths, rl.curriculum_gate) \
                if rl.start_curriculum else None
        self.rng = np.random.default_rng(seed)
        n = rl.noise
        self.noise = OrnsteinUhlenbeckNoise(len(low), n.theta, n.sigma_max, self.rng, mu=n.mu, dt=n.dt)
        # the OU sample in the action's units: the rooms' (v, w) take it as it is (m/s and rad/s, as the thesis);
        # a gym task's Box gets it per unit of half its range, so that sigma means the same for any task
        self.noise_scale = (high - low) / 2 if task else np.ones(len(low))
        self.episode = 0  # episodes done
        self.schedule_start = 0  # episode at which the noise schedule last (re)started
        self.logs: list[EpisodeLog] = []
        self.trajectories: dict[str, list[np.ndarray]] = {k: [] for k in TRAJECTORY_FIELDS}
        env.reset(seed=seed)
        # the evaluation episodes' own streams: the env's draws while they play, and their random starts
        self.evaluations: list[EvaluationLog] = []
        self.eval_env_rng = np.random.default_rng([seed, 1]).bit_generator.state
        self.eval_rng = np.random.default_rng([seed, 2])
        self.free_starts = None  # the reachable cells for rl.evaluation.starts=random, made when first needed

    def sigma(self) -> float:
        n = self.rl.noise
        return linear_sigma(self.episode - self.schedule_start, n.sigma_max, n.sigma_min, n.decay_episodes)

    def run_episode(self) -> EpisodeLog:
        start = time.perf_counter()
        env, agent, rl = self.env, self.agent, self.rl
        # a start curriculum's pose for the first episodes (its draws only where one is set: the defaults' random
        # streams stay as they were)
        options = None
        if self.curriculum is not None:  # in a room that draws its target per episode, the target first
            target = self.curriculum.target(self.episode + 1, self.rng)
            pose = self.curriculum.start(self.episode + 1, self.rng, [log.outcome for log in self.logs], target)
            options = {"start": pose, "target": target} if pose is not None else None
        obs, info = env.reset(options=options)
        self.state.reset()  # a recurrent encoder starts the episode from its zero hidden state
        self.noise.reset()
        self.noise.sigma = sigma = self.sigma()
        s = self.state(obs, info)
        poses, targets, qs, actions, rewards = [], [], [], [], []
        while True:
            action, q = agent.act(s) if self.samples else agent.act(s, self.noise() * self.noise_scale)
            if not np.isfinite(action).all():  # a diverged actor (or state): stop before the env drives on it
                raise RlDivergedError(f"the action turned {action.tolist()} at episode {self.episode + 1}, step "
                                      f"{len(rewards) + 1} (state {np.asarray(s).tolist()})")
            poses.append(info["pose"])
            targets.append(info["target"])  # a room that draws its target per episode logs which
            qs.append(q)
            next_obs, reward, terminated, truncated, next_info = env.step(action)
            s2 = self.state(next_obs, next_info)
            learned = reward if self.learning_reward is None else \
                self.learning_reward(reward, info, next_info, terminated)  # eq. 4.3 unless rl.reward says
            self.replay.add(s, action, learned, s2, terminated)  # a time-out is not terminal: it bootstraps
            info = next_info
            if self.online is not None:
                self.online.memory.add(obs, action, reward, terminated or truncated)
            actions.append(action)
            rewards.append(reward)
            s, obs = s2, next_obs
            if terminated or truncated:
                break
        steps = len(rewards)
        critic_losses, actor_losses = [], []
        if len(self.replay) >= rl.batch_size:
            bound = self._critic_loss_bound()
            for batch in self.replay.batches(steps * rl.updates_per_step, rl.batch_size, self.rng):
                log = agent.update(batch)
                actor_ok = log.actor_loss is None or math.isfinite(log.actor_loss)  # None: a delayed actor step
                if not (math.isfinite(log.critic_loss) and actor_ok):
                    which = "critic" if not math.isfinite(log.critic_loss) else "actor"
                    raise RlDivergedError(f"the {which} loss turned {getattr(log, which + '_loss')} at episode "
                                          f"{self.episode + 1}, update {len(critic_losses) + 1}")
                if log.critic_loss > bound:
                    raise RlDivergedError(f"the critic loss reached {log.critic_loss:.3g} at episode "
                                          f"{self.episode + 1}, update {len(critic_losses) + 1}, beyond {bound:.3g}, "
                                          "far more than a critic of these rewards can be off")
                critic_losses.append(log.critic_loss)
                if log.actor_loss is not None:
                    actor_losses.append(log.actor_loss)
        self.episode += 1
        retrained = self._maybe_retrain()
        ep = self.episode
        self.trajectories["episode"].append(np.full(steps, ep, np.int32))
        self.trajectories["step"].append(np.arange(steps, dtype=np.int32))
        self.trajectories["pose"].append(np.asarray(poses, np.float32))
        self.trajectories["target"].append(np.asarray(targets, np.float32))
        self.trajectories["q"].append(np.asarray(qs, np.float32))
        self.trajectories["action"].append(np.asarray(actions, np.float32))
        self.trajectories["reward"].append(np.asarray(rewards, np.float32))
        mean = lambda xs: float(np.mean(xs)) if xs else float("nan")  # noqa: E731
        log = EpisodeLog(ep, steps, float(np.sum(rewards)), float(rewards[-1]), info["outcome"],
                         float("nan") if self.samples else sigma, mean(critic_losses), mean(actor_losses),
                         time.perf_counter() - start, retrained, agent.alpha if self.samples else None)
        self.logs.append(log)
        ev = rl.evaluation
        if ev.episodes and (ep == rl.episodes or (ev.every and ep % ev.every == 0)):
            self.evaluate()
        return log

    def evaluate(self) -> EvaluationLog:
        """Plays ``rl.evaluation.episodes`` episodes with the deterministic policy, no noise and no learning, from
        the room's start or random free starts, on the evaluation streams; the training streams are put back."""
        env, ev = self.env, self.rl.evaluation
        training = env.np_random.bit_generator.state
        env.np_random.bit_generator.state = self.eval_env_rng
        outcomes, steps, rewards = [], [], []
        try:
            for _ in range(ev.episodes):
                start = self._free_start() if ev.starts == "random" and env.room.gym is None else None
                obs, info = env.reset(options={"start": start} if start is not None else None)
                self.state.reset()
                s, total, n = self.state(obs, info), 0.0, 0
                while True:
                    action = self.agent.act(s, explore=False)[0] if self.samples else self.agent.act(s)[0]
                    obs, reward, terminated, truncated, info = env.step(action)
                    s, total, n = self.state(obs, info), total + reward, n + 1
                    if terminated or truncated:
                        break
                outcomes.append(info["outcome"])
                steps.append(n)
                rewards.append(total)
        finally:
            self.eval_env_rng = env.np_random.bit_generator.state
            env.np_random.bit_generator.state = training
        log = EvaluationLog(self.episode, len(outcomes), float(np.mean([o == "target" for o in outcomes])),
                            float(np.mean(steps)), float(np.mean(rewards)), " ".join(outcomes))
        self.evaluations.append(log)
        return log

    def _free_start(self) -> tuple[float, float, float]:
        """A pose drawn on the evaluation stream: a reachable free cell of the room and a uniform heading."""
        if self.free_starts is None:
            target = self.env.room.targets[self.env.room.target]
            paths = self.paths or robot_paths(self.env.room, self.env.robot_cfg.collision_distance_m)
            cells = paths.cell_positions(paths.reachable(target))
            far = np.hypot(*(cells - np.asarray(target)).T) > self.env.room.target_radius_m  # not already there
            self.free_starts = cells[far]
        x, y = self.free_starts[self.eval_rng.integers(len(self.free_starts))]
        return float(x), float(y), float(self.eval_rng.uniform(-math.pi, math.pi))

    def _critic_loss_bound(self) -> float:
        """The largest critic loss a learning critic can show: values are within max|r| / (1 - gamma) of zero, so a
        TD error beyond twice that is not learning; 10^4 times its square leaves room for SAC's entropy terms and
        early noise. A loss above it (1e22, say) is a diverged critic, judged against the rewards it learns."""
        r = np.abs(self.replay.r[: len(self.replay)])
        q_max = max(float(r.max()) if len(r) else 0.0, 1.0) / (1.0 - min(self.rl.gamma, 0.999))
        return 1e4 * (2.0 * q_max) ** 2

    def _maybe_retrain(self) -> bool:
        """Algorithm 5: every ``every`` episodes (not after the last), retrain the encoder from the SRL
        memory, then clear the now stale replay memory and restart the noise schedule (4.2.1)."""
        online = self.online
        if online is None or self.episode % online.config.every or self.episode >= self.rl.episodes:
            return False
        retrain_encoder(online.encoder, online.memory, online.priors, online.config.epochs,
                        self.seed + self.episode, self.device, online.sequence_length, online.stream_dtype)
        self.replay.clear()
        self.schedule_start = self.episode
        return True

    def trajectory_arrays(self) -> dict[str, np.ndarray]:
        out = {}
        for k, parts in self.trajectories.items():
            empty = {"pose": (0, 3), "target": (0, 2)}.get(k, 0)
            out[k] = np.concatenate(parts) if parts else np.zeros(empty, np.float32)
        return out

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue: networks, optimisers, replay, noise, RNG states, logs."""
        d: dict[str, Any] = {
            "episode": self.episode, "schedule_start": self.schedule_start, "agent": self.agent.state_dict(),
            "replay": {k: torch.from_numpy(np.ascontiguousarray(v)) if isinstance(v, np.ndarray) else v
                       for k, v in self.replay.state_dict().items()},
            "noise_x": torch.from_numpy(self.noise.x.copy()),
            "rng": self.rng.bit_generator.state, "env_rng": self.env.np_random.bit_generator.state,
            "torch_rng": torch.get_rng_state(), "logs": [log.row() for log in self.logs],
            "evaluations": [e.row() for e in self.evaluations], "eval_env_rng": self.eval_env_rng,
            "eval_rng": self.eval_rng.bit_generator.state,
            "trajectories": {k: torch.from_numpy(v) for k, v in self.trajectory_arrays().items()},
        }
        if self.online is not None:
            d["online"] = {"encoder": self.online.encoder.state_dict(), "memory": self.online.memory.state_dict()}
        return d

    def load_state_dict(self, d: dict[str, Any]) -> None:
        self.episode, self.schedule_start = int(d["episode"]), int(d["schedule_start"])
        self.agent.load_state_dict(d["agent"])
        self.replay.load_state_dict({k: v.numpy() if isinstance(v, torch.Tensor) else v
                                     for k, v in d["replay"].items()})
        self.noise.x = d["noise_x"].numpy().copy()
        self.rng.bit_generator.state = d["rng"]
        self.env.np_random.bit_generator.state = d["env_rng"]
        torch.set_rng_state(d["torch_rng"])
        self.logs = [EpisodeLog(**row) for row in d["logs"]]
        self.evaluations = [EvaluationLog(**row) for row in d.get("evaluations", [])]
        if "eval_env_rng" in d:
            self.eval_env_rng = d["eval_env_rng"]
            self.eval_rng.bit_generator.state = d["eval_rng"]
        traj = {k: v.numpy() for k, v in d["trajectories"].items()}
        if "target" not in traj:  # a checkpoint written before targets were logged: unknown, NaN, one per step
            traj["target"] = np.full((len(traj["pose"]), 2), np.nan, np.float32)
        self.trajectories = {k: [traj[k]] if len(traj[k]) else [] for k in TRAJECTORY_FIELDS}
        if self.online is not None:
            self.online.encoder.load_state_dict(d["online"]["encoder"])
            self.online.encoder.eval()
            self.online.memory.load_state_dict(d["online"]["memory"])
