"""The experiment tracker (conf/logger/) that train-srl, train-rl, plot and sweep report a run to, and its checks.

Which tracker a run was reported to is no part of what the run is: no identity and no artefact records it.
"""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import MISSING

from srlcli.errors import ConfigError

LOGGER_KINDS = ("csv", "tensorboard", "mlflow")
# The keys each tracker reads (conf/logger/<kind>.yaml sets them). A key set for another tracker than the chosen
# one is a slip (logger.tracking_uri without logger=mlflow) and refused.
LOGGER_KEYS = {"csv": (), "tensorboard": ("save_dir",), "mlflow": ("tracking_uri", "experiment", "artifact_location")}
_OPTIONAL_KEYS = ("artifact_location",)


@dataclass
class LoggerConfig:
    """One of conf/logger/: where a run's losses or episode metrics, its config and its figures are reported
    besides its own files (csv: nowhere besides)."""

    kind: str = MISSING  # csv | tensorboard | mlflow: conf/logger/<kind>.yaml
    save_dir: str = ""  # tensorboard: event files in <save_dir>/<env>/<srl|rl>/<run>/
    tracking_uri: str = ""  # mlflow: a store (sqlite:///<path>.db) or a server (http://host:5000)
    experiment: str = ""  # mlflow: the experiment the runs are logged to
    # mlflow: where a new experiment in a sqlite store keeps figures and config ("": MLflow's default); a server
    # keeps them where it was started to
    artifact_location: str = ""


def validate_logger(c: LoggerConfig) -> None:
    """Raises ConfigError for an unknown tracker, a key the chosen one does not read, or an empty key it needs."""
    if c.kind not in LOGGER_KINDS:
        raise ConfigError(f"logger.kind={c.kind!r} is unknown; choose logger={', logger='.join(LOGGER_KINDS)}")
    for kind, keys in LOGGER_KEYS.items():
        for key in keys:
            value = getattr(c, key)
            if kind != c.kind and value:
                raise ConfigError(f"logger.{key}={value!r} is read by logger={kind} only, but this run's logger is "
                                  f"{c.kind}: add logger={kind}, or drop logger.{key}")
            if kind == c.kind and not value and key not in _OPTIONAL_KEYS:
                raise ConfigError(f"logger.{key} is empty, and logger={kind} needs it: give one, or leave it at "
                                  f"conf/logger/{kind}.yaml's value")
