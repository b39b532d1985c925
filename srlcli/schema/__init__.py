"""Typed config schemas (structured configs) and their range checks.

Hydra merges every YAML file into these dataclasses, so a misspelt key or a wrong type fails during
composition. Ranges and cross-field limits (v_max above the robot's 0.26 m/s, say) are checked by
``validate_*`` right after composition, before any work, with the full key in the message.

One module per config group, each dataclass with its validator: ``world`` (robot and room), ``collect``,
``srl`` (encoder, prior set, train-srl), ``rl`` (DDPG, state, train-rl), ``analysis`` (evaluate, plot,
compare, report), ``orchestration`` (sweep, calibrate) and ``logger`` (the experiment tracker); ``checks``
holds the shared checks. The names a
config may give (priors, architectures, reward options) are plain data here, and the registries in
``srlcli/srl/`` and ``srlcli/rl/`` are keyed on them, so the schema imports neither.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, ListConfig, OmegaConf

from srlcli.runs.layout import register_resolvers
from srlcli.schema.analysis import (
    ArchiveConfig,
    CompareConfig,
    EvaluateConfig,
    KnnConfig,
    PagesConfig,
    PlotConfig,
    ReportConfig,
    validate_archive,
    validate_compare,
    validate_evaluate,
    validate_plot,
    validate_report,
)
from srlcli.schema.collect import CollectConfig, OUNoiseConfig, validate_collect
from srlcli.schema.logger import LOGGER_KINDS, LoggerConfig, validate_logger
from srlcli.schema.orchestration import (
    SWEEP_STAGES,
    CalibrateConfig,
    SweepConfig,
    validate_calibrate,
    validate_sweep,
)
from srlcli.schema.rl import (
    APPENDABLE_NAMES,
    COLLISION_OPTIONS,
    DISTANCE_OPTIONS,
    ROOM_GROUND_TRUTH,
    DdpgConfig,
    DdpgNoiseConfig,
    LearnedStateRlConfig,
    OnlineSrlConfig,
    RlRewardConfig,
    StateConfig,
    StateSource,
    TrainRlConfig,
    train_rl_schema,
    validate_ddpg,
    validate_state,
    validate_train_rl,
)
from srlcli.schema.srl import (
    ARCHITECTURE_NAMES,
    CONTEXTS,
    PRIOR_NAMES,
    REWARD_VARIATIONS,
    EncoderConfig,
    PriorSetConfig,
    TrainSrlConfig,
    validate_encoder,
    validate_priors,
    validate_train_srl,
)
from srlcli.schema.world import (
    OUTCOMES,
    ActionLimits,
    BlockConfig,
    CameraConfig,
    CueConfig,
    DriveMode,
    EnvConfig,
    GymTaskConfig,
    LidarConfig,
    PoseConfig,
    RewardConfig,
    RobotConfig,
    WallConfig,
    ground_truth_names,
    observed_shapes,
    validate_env,
    validate_robot,
    wall_extent,
)

__all__ = [
    "APPENDABLE_NAMES", "ARCHITECTURE_NAMES", "COLLISION_OPTIONS", "CONTEXTS", "DISTANCE_OPTIONS", "PRIOR_NAMES",
    "LOGGER_KINDS", "OUTCOMES", "REWARD_VARIATIONS", "ROOM_GROUND_TRUTH", "SWEEP_STAGES",
    "ActionLimits", "ArchiveConfig", "BlockConfig", "CalibrateConfig", "CameraConfig", "CollectConfig",
    "CompareConfig", "CueConfig",
    "DdpgConfig", "DdpgNoiseConfig", "DriveMode", "EncoderConfig", "EnvConfig", "EvaluateConfig", "GymTaskConfig",
    "KnnConfig",
    "LidarConfig", "LoggerConfig", "OUNoiseConfig", "OnlineSrlConfig", "PagesConfig", "PlotConfig", "PoseConfig",
    "PriorSetConfig",
    "ReportConfig", "RewardConfig", "RlRewardConfig", "RobotConfig", "StateConfig", "StateSource", "SweepConfig",
    "LearnedStateRlConfig", "TrainRlConfig", "TrainSrlConfig", "WallConfig",
    "ground_truth_names", "observed_shapes", "register_schemas", "to_object",
    "validate_archive", "validate_calibrate", "validate_collect", "validate_compare", "validate_ddpg",
    "validate_encoder",
    "validate_env", "validate_evaluate", "validate_logger", "validate_plot", "validate_priors", "validate_report",
    "validate_robot",
    "train_rl_schema", "validate_state", "validate_sweep", "validate_train_rl", "validate_train_srl", "wall_extent",
]


def digest(*values: Any) -> str:
    """Returns 8 hex digits of a hash of config values (nodes or scalars): ``${digest:${priors.weights}}`` names
    a run after the values it was trained with, so runs of other weights never share a folder."""
    plain = [OmegaConf.to_container(v, resolve=True) if isinstance(v, (DictConfig, ListConfig)) else v for v in values]
    return hashlib.sha256(json.dumps(plain, sort_keys=True).encode()).hexdigest()[:8]


# Registered on import: a sweep job in another process (joblib) resolves its config without the CLI's set-up.
if not OmegaConf.has_resolver("digest"):
    OmegaConf.register_new_resolver("digest", digest)
register_resolvers()  # the run names the configs interpolate (${srl_run:...}, ${rl_run:...})


def register_schemas() -> None:
    """Registers the schemas with Hydra's ConfigStore so primary configs can name them as defaults."""
    cs = ConfigStore.instance()
    # Group files (env/, robot/) are checked through the typed fields of the primary schema they merge into.
    cs.store(name="collect_schema", node=CollectConfig)
    cs.store(name="train_srl_schema", node=TrainSrlConfig)
    cs.store(name="train_rl_schema", node=TrainRlConfig)
    cs.store(name="train_rl_learned_schema", node=LearnedStateRlConfig)  # conf/state_needs/srl.yaml
    cs.store(name="evaluate_schema", node=EvaluateConfig)
    cs.store(name="sweep_schema", node=SweepConfig)
    cs.store(name="plot_schema", node=PlotConfig)
    cs.store(name="compare_schema", node=CompareConfig)
    cs.store(name="report_schema", node=ReportConfig)
    cs.store(name="calibrate_schema", node=CalibrateConfig)
    cs.store(name="archive_schema", node=ArchiveConfig)
    cs.store(name="pages_schema", node=PagesConfig)


def to_object(cfg: DictConfig | Any, schema: type) -> Any:
    """Returns the config as a typed dataclass instance (merging it over ``schema`` first)."""
    merged = OmegaConf.merge(OmegaConf.structured(schema), cfg)
    return OmegaConf.to_object(merged)
