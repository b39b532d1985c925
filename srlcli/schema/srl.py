"""The encoder (conf/encoder/), the prior set (conf/priors/) and srl train-srl's schema, and their checks."""

from __future__ import annotations

from dataclasses import dataclass, field

from omegaconf import MISSING

from srlcli.errors import ConfigError
from srlcli.schema.checks import check, check_device, check_out_root, check_precision, check_run_name
from srlcli.schema.logger import LoggerConfig, validate_logger
from srlcli.schema.world import EnvConfig, RobotConfig, validate_env, validate_robot

# The names a config may give; srlcli/srl/ keys its registries on them (tests/test_layout.py holds them equal).
ARCHITECTURE_NAMES = ("late_fusion", "early_fusion", "rgb_pooled", "recurrent", "pca")  # srl.encoders.ARCHITECTURES
# the architectures that need no lidar: the pooled camera encoder, and PCA (it projects what the observation holds)
CAMERA_ONLY_ARCHITECTURES = ("rgb_pooled", "pca")
CONTEXTS = ("episode", "window")  # what a recurrent state has seen: the episode so far, or its last L steps
SEQUENCES = ("window", "episode")  # where a recurrent encoder's training sequence starts (priors.sequences)
PRIOR_NAMES = (  # srl.priors.PRIORS
    "temporal_coherence", "temporal_coherence_continuous",
    "proportionality_action", "proportionality_reward", "proportionality_continuous",
    "proportionality_continuous_reward", "proportionality_unconditioned",
    "causality_action_reward", "causality_continuous_reward", "causality_continuous", "causality_unconditioned",
    "repeatability_action", "repeatability_reward", "repeatability_continuous", "repeatability_continuous_reward",
    "repeatability_unconditioned",
)
REWARD_VARIATIONS = ("next", "eq3_5", "algorithm4")  # the readings of Delta r_t (srl.pairing.PairMemory.from_arrays)
# The other SRL methods' losses a prior set may weigh (srl.methods.METHODS; docs/methods.md), and how an encoder is
# fitted: by gradient on the weighted losses, by PCA of the raw observations, or not at all (random weights).
METHOD_NAMES = ("autoencoder", "vae", "inverse", "forward", "reward", "supervised")
FITS = ("gradient", "pca", "random")


@dataclass
class EncoderConfig:
    """One of conf/encoder/: the architecture (fig. 4.5-4.7) and its widths."""

    name: str = MISSING
    arch: str = MISSING  # late_fusion | early_fusion | rgb_pooled | recurrent | pca
    state_dim: int = 5
    camera_channels: list[int] = field(default_factory=lambda: [4, 8])
    lidar_channels: list[int] = field(default_factory=lambda: [8])
    stream_width: int = 64  # early fusion: width of each stream before fusing
    hidden: list[int] = field(default_factory=list)  # layers after fusion (early fusion, rgb_pooled)
    output_noise_std: float = 1e-6
    # The camera stream on channels-last tensors: about 1.6x faster training on 100 x 100 frames (the gym tasks),
    # no faster on the rooms' 32 x 24; other kernels, so not the same bits as the default
    channels_last: bool = False
    # The recurrent encoder (fig. 4.8) only; None elsewhere (and then left out of artefact identities).
    base: str | None = None  # whose conv streams feed the LSTM: late_fusion | early_fusion
    lstm_hidden: int | None = None  # units per LSTM layer (256)
    lstm_layers: int | None = None  # 2
    dropout: float | None = None  # between and after the LSTM layers
    sequence_length: int | None = None  # training length L; None: the room's env.sequence_length
    context: str | None = None  # what a state has seen at rollout: episode (None) | window (the last L steps)


@dataclass
class PriorSetConfig:
    """One of conf/priors/: which priors with which weights (w1-w4), L2 weight w5, parameters, training."""

    name: str = MISSING
    description: str = ""
    weights: dict[str, float] = MISSING  # prior name (srlcli.srl.priors.PRIORS) -> weight
    l2_weight: float = 0.0
    # The thesis's values (4.2.2), shared by every prior set: a set's file writes only what it changes.
    eps: float = 0.01  # partner condition ||a_t1 - a_t2|| < eps (eqs. 3.8-3.10)
    kappa: float = 0.01  # partner condition |Delta r_t1 - Delta r_t2| < kappa (eqs. 3.5, 3.6)
    mu: float = 0.1  # partner condition |r_t1+1 - r_t2+1| > mu (eq. 3.9)
    alpha: float = 2.0  # e^{-alpha ||a_t||} in temporal coherence (eq. 3.11)
    beta: float = 10.0  # e^{-beta ||a_t1 - a_t2||^2} in the continuous priors (eqs. 3.12-3.14)
    lr: float = 5e-4  # Adam's learning rate (set 1: 1e-3)
    batch_size: int = 256  # anchors per step
    epochs: int = 20
    split_size: int = 1000  # memory split scanned per step of the partner search (algorithms 3, 4)
    # Delta r_t of the reward-variation priors (sets 2, 4): "next" r_{t+2} - r_{t+1} as algorithm 4 indexes
    # memory entries, "eq3_5" r_{t+1} - r_t as eq. 3.5 defines it, "algorithm4" |r_{t+2} - r_{t+1}|: algorithm 4
    # as printed, with its norm (a rise and a fall of equal size match)
    reward_variation: str = "next"
    # Other SRL methods (docs/methods.md); the defaults are the robotic priors alone, as before these keys existed
    # (srlcli.provenance.ADDED_KEYS leaves them out of identities at these values).
    objective: dict[str, float] = field(default_factory=dict)  # method (srl.methods.METHODS) -> weight; {}: none
    fit: str = "gradient"  # gradient (the weighted losses, Adam) | pca (of the raw observations) | random (untrained)
    vae_beta: float = 1.0  # weight of the VAE's KL term; 1: SRL Zoo's kullbackLeiblerLoss default (Kingma & Welling)
    decoder_hidden: list[int] = field(default_factory=lambda: [50, 50])  # SRL Zoo's DenseAutoEncoder decoder
    # The inverse, forward and reward models' MLPs: SRL Zoo's reward net (its inverse and forward nets are linear)
    model_hidden: list[int] = field(default_factory=lambda: [32, 16])
    # How a recurrent encoder's training sequences run (the defaults are the thesis's, 4.2.3; docs/guide.md):
    # "window": each sample's last L observations from the zero state, with ``burn_in`` B more in front that the
    # LSTM runs through without gradient to set its hidden state (R2D2's burn-in); "episode": from its episode's
    # first observation, the gradient cut every ``tbptt`` steps (truncated backpropagation; 0: never cut).
    sequences: str = "window"
    burn_in: int = 0
    tbptt: int = 0


@dataclass
class TrainSrlConfig:
    env: EnvConfig = MISSING
    robot: RobotConfig = MISSING
    priors: PriorSetConfig = MISSING
    encoder: EncoderConfig = MISSING
    logger: LoggerConfig = MISSING  # the experiment tracker the losses are reported to (no part of the run)
    dataset: str = MISSING  # outputs/<env>/data/<dataset>.npz, written by srl collect
    seed: int = MISSING
    device: str = MISSING  # auto (CUDA when present), cpu, cuda, cuda:1, ...
    precision: str = MISSING  # the encoder's conv streams: auto (bf16 where the hardware has it), fp32, bf16
    run: str = MISSING  # run folder name under outputs/<env>/srl/
    overwrite: bool = MISSING
    resume: bool = MISSING  # continue an interrupted run from its last finished epoch
    out_root: str = MISSING
    max_samples: int = MISSING  # use only the first N dataset samples (0: all)


def validate_encoder(e: EncoderConfig, env: EnvConfig) -> None:
    """Raises ConfigError naming the first encoder key (or the room's sequence length) outside its range."""
    if e.arch not in ARCHITECTURE_NAMES:
        raise ConfigError(f"encoder.arch={e.arch!r} is unknown; known: {', '.join(ARCHITECTURE_NAMES)}")
    check(e.state_dim >= 1, "encoder.state_dim", e.state_dim, "must be >= 1")
    for key in ("camera_channels", "lidar_channels", "hidden"):
        check(all(c >= 1 for c in getattr(e, key)), f"encoder.{key}", list(getattr(e, key)), "each must be >= 1")
    check(e.output_noise_std >= 0, "encoder.output_noise_std", e.output_noise_std, "must be >= 0")
    if env.sequence_length is not None:
        check(env.sequence_length >= 1, "env.sequence_length", env.sequence_length, "must be >= 1")
    if e.arch != "recurrent":
        return
    check(e.base in ("late_fusion", "early_fusion"), "encoder.base", e.base, "use late_fusion or early_fusion")
    for key in ("lstm_hidden", "lstm_layers"):
        check(getattr(e, key) is not None and getattr(e, key) >= 1, f"encoder.{key}", getattr(e, key),
              "must be >= 1")
    check(e.dropout is not None and 0 <= e.dropout < 1, "encoder.dropout", e.dropout, "must be in [0, 1)")
    check(e.context is None or e.context in CONTEXTS, "encoder.context", e.context,
          "use episode (carry the hidden state through the episode) or window (the last L observations)")
    if e.sequence_length is not None:
        check(e.sequence_length >= 1, "encoder.sequence_length", e.sequence_length,
              "must be >= 1 (or null: the room's env.sequence_length)")


def validate_encoder_fits(e: EncoderConfig, env: EnvConfig) -> None:
    """Raises ConfigError when the encoder needs a sensor the env does not give (a gym task has no lidar)."""
    check(env.gym is None or e.arch in CAMERA_ONLY_ARCHITECTURES, "encoder", e.name,
          f"task '{env.name}' gives the camera alone: use encoder=rgb_pooled (fig. 4.6), or method=pca")


def validate_priors(p: PriorSetConfig) -> None:
    """Raises ConfigError naming the first prior-set key outside its range, an unknown prior or method."""
    check(p.fit in FITS, "priors.fit", p.fit, f"use {', '.join(FITS)}")
    if p.fit == "gradient":
        check(len(p.weights) + len(p.objective) >= 1, "priors.weights", dict(p.weights),
              "need at least one prior (or a method in priors.objective)")
    else:
        check(not p.weights and not p.objective, "priors.fit", p.fit,
              "trains no loss: leave priors.weights and priors.objective empty")
    for method, weight in p.objective.items():
        if method not in METHOD_NAMES:
            raise ConfigError(f"priors.objective.{method}: unknown method '{method}'; "
                              f"known methods: {', '.join(METHOD_NAMES)}")
        check(weight >= 0, f"priors.objective.{method}", weight, "must be >= 0")
    check(p.vae_beta >= 0, "priors.vae_beta", p.vae_beta, "must be >= 0")
    for key in ("decoder_hidden", "model_hidden"):
        check(all(h >= 1 for h in getattr(p, key)), f"priors.{key}", list(getattr(p, key)), "each must be >= 1")
    for prior, weight in p.weights.items():
        if prior not in PRIOR_NAMES:
            raise ConfigError(f"priors.weights.{prior}: unknown prior '{prior}'; "
                              f"known priors: {', '.join(PRIOR_NAMES)}")
        check(weight >= 0, f"priors.weights.{prior}", weight, "must be >= 0")
    for key in ("eps", "kappa", "mu", "alpha", "beta", "l2_weight"):
        check(getattr(p, key) >= 0, f"priors.{key}", getattr(p, key), "must be >= 0")
    check(p.lr > 0, "priors.lr", p.lr, "must be > 0")
    check(p.batch_size >= 2, "priors.batch_size", p.batch_size, "must be >= 2")
    check(p.epochs >= 1, "priors.epochs", p.epochs, "must be >= 1")
    check(p.split_size >= 1, "priors.split_size", p.split_size, "must be >= 1")
    check(p.reward_variation in REWARD_VARIATIONS, "priors.reward_variation", p.reward_variation,
          "must be next (r_{t+2} - r_{t+1}, algorithm 4's indices), eq3_5 (r_{t+1} - r_t, eq. 3.5) or algorithm4 "
          "(|r_{t+2} - r_{t+1}|, algorithm 4 with its norm)")


def validate_method_fits(p: PriorSetConfig, e: EncoderConfig) -> None:
    """Raises ConfigError when the prior set's method cannot train this encoder (PCA, recurrent)."""
    check((p.fit == "pca") == (e.arch == "pca"), "priors.fit", p.fit,
          "fit=pca fits encoder=pca (and encoder=pca is fitted by nothing else): use method=pca")
    check(e.arch != "recurrent" or (p.fit == "gradient" and not p.objective), "priors", p.name,
          "the other SRL methods (priors.objective, fit) train non-recurrent encoders only")
    check(p.sequences in SEQUENCES, "priors.sequences", p.sequences,
          "must be window (each sample's last L steps) or episode (from its episode's start)")
    check(p.burn_in >= 0, "priors.burn_in", p.burn_in, "must be >= 0 (0: none)")
    check(p.tbptt >= 0, "priors.tbptt", p.tbptt, "must be >= 0 (0: the gradient runs back to the episode's start)")
    check(e.arch == "recurrent" or (p.sequences, p.burn_in, p.tbptt) == ("window", 0, 0), "priors.sequences",
          f"{p.sequences} burn_in={p.burn_in} tbptt={p.tbptt}",
          f"encoder '{e.name}' sees one observation; sequences, burn_in and tbptt train a recurrent encoder")
    check(p.sequences == "window" or not p.burn_in, "priors.burn_in", p.burn_in,
          "an episode sequence starts at the episode's start and has nothing to burn in: use 0, or sequences=window")
    check(p.sequences == "episode" or not p.tbptt, "priors.tbptt", p.tbptt,
          "truncates an episode sequence: set priors.sequences=episode too, or use 0")


def validate_train_srl(cfg: TrainSrlConfig) -> None:
    """Raises ConfigError naming the first train-srl key outside its range or an unknown prior."""
    check_out_root(cfg.out_root)
    validate_robot(cfg.robot)
    validate_env(cfg.env, cfg.robot)
    validate_priors(cfg.priors)
    validate_encoder(cfg.encoder, cfg.env)
    validate_encoder_fits(cfg.encoder, cfg.env)
    validate_method_fits(cfg.priors, cfg.encoder)
    check(cfg.seed >= 0, "seed", cfg.seed, "must be >= 0")
    check(cfg.max_samples >= 0, "max_samples", cfg.max_samples, "must be >= 0 (0: all)")
    check_run_name(cfg.run)
    check_device(cfg.device)
    check_precision(cfg.precision)
    validate_logger(cfg.logger)
