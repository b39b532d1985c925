"""Every default is written once: a key a command's or a group's YAML sets has no default in its schema
dataclass (the YAML holds the value; the dataclass its type, its check and its meaning), and a ground-truth run's
config names no prior set and no encoder."""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

import pytest
from omegaconf import MISSING, OmegaConf

import srlcli.schema as schema
from srlcli.config import compose_config
from srlcli.paths import conf_dir
from srlcli.schema.analysis import VideoConfig
from srlcli.schema.rl import EvaluationConfig
from srlcli.sweep import stage_config

# Each schema dataclass whose values one YAML file writes, and the node of that file it fills.
WRITTEN_IN_YAML = {
    schema.DdpgConfig: ("rl/ddpg.yaml", ""), schema.DdpgNoiseConfig: ("rl/ddpg.yaml", "noise"),
    schema.RlRewardConfig: ("rl/ddpg.yaml", "reward"), EvaluationConfig: ("rl/ddpg.yaml", "evaluation"),
    schema.RobotConfig: ("robot/waffle_pi.yaml", ""), schema.LidarConfig: ("robot/waffle_pi.yaml", "lidar"),
    schema.CameraConfig: ("robot/waffle_pi.yaml", "camera"), schema.CollectConfig: ("collect.yaml", ""),
    schema.OUNoiseConfig: ("collect.yaml", "noise"), schema.TrainSrlConfig: ("train_srl.yaml", ""),
    schema.TrainRlConfig: ("train_rl.yaml", ""), schema.SweepConfig: ("sweep.yaml", ""),
    schema.CompareConfig: ("compare.yaml", ""), schema.ReportConfig: ("report.yaml", ""),
    schema.CalibrateConfig: ("calibrate.yaml", ""), schema.ArchiveConfig: ("archive.yaml", ""),
    schema.PagesConfig: ("pages.yaml", ""), schema.EvaluateConfig: ("evaluate.yaml", ""),
    schema.KnnConfig: ("evaluate.yaml", "knn"), schema.PlotConfig: ("plot.yaml", ""),
    VideoConfig: ("plot.yaml", "video"),
}
# Each config group, the schema its option files fill, and a command that composes it.
GROUP_SCHEMAS = {"env": (schema.EnvConfig, "collect"), "priors": (schema.PriorSetConfig, "train_srl"),
                 "encoder": (schema.EncoderConfig, "train_srl"), "state": (schema.StateConfig, "train_rl"),
                 "logger": (schema.LoggerConfig, "train_rl"), "robot": (schema.RobotConfig, "collect"),
                 "rl": (schema.DdpgConfig, "train_rl")}


def _has_default(f: dataclasses.Field) -> bool:
    given = f.default is not dataclasses.MISSING and f.default != MISSING
    return given or f.default_factory is not dataclasses.MISSING


@pytest.mark.parametrize("cls", WRITTEN_IN_YAML, ids=lambda c: c.__name__)
def test_a_value_the_yaml_writes_has_no_second_default_in_the_dataclass(cls: type):
    file, node = WRITTEN_IN_YAML[cls]
    written = OmegaConf.to_container(OmegaConf.load(conf_dir() / file), resolve=False)
    for part in filter(None, node.split(".")):
        written = written[part]
    assert written, f"conf/{file}:{node} is empty: the table above names the wrong node"
    both = [f.name for f in dataclasses.fields(cls) if f.name in written and not isinstance(written[f.name], dict)
            and _has_default(f)]
    assert not both, f"{cls.__name__} and conf/{file} both give {both}: keep the value in the YAML alone"


def _defaulted_keys(cls: type, written: dict, where: str = ""):
    """The dotted keys of ``written`` (a group file's values) whose field in ``cls`` has a default, with it."""
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if f.name not in written:
            continue
        inner = [t for t in (hints[f.name], *typing.get_args(hints[f.name])) if dataclasses.is_dataclass(t)]
        if inner and isinstance(written[f.name], dict):
            yield from _defaulted_keys(inner[0], written[f.name], f"{where}{f.name}.")
        elif _has_default(f):
            yield f"{where}{f.name}", f.default_factory() if f.default is dataclasses.MISSING else f.default


def _at(node: dict, key: str):
    for part in key.split("."):
        node = node[part]
    return node


@pytest.mark.parametrize("group", GROUP_SCHEMAS)
def test_a_group_option_writes_only_what_differs_from_its_schema(group: str):
    # a value every option shares is written once, in the schema; an option that says the same again is a
    # second copy, unless it puts back a value the option it extends changed
    cls, command = GROUP_SCHEMAS[group]
    repeated = []
    for path in sorted((Path(conf_dir()) / group).glob("*.yaml")):
        raw = OmegaConf.load(path)
        written = OmegaConf.to_container(raw, resolve=False)
        parents = [d for d in raw.get("defaults", []) if isinstance(d, str) and d != "_self_"]
        for key, default in _defaulted_keys(cls, written):
            if _at(written, key) != default:
                continue
            inherited = [_at(OmegaConf.to_container(compose_config(command, [f"{group}={p}"])[group]), key)
                         for p in parents]
            if not any(value != default for value in inherited):
                repeated.append(f"{path.name}:{key}")
    assert not repeated, f"conf/{group}/ repeats its schema's defaults: {repeated}"


def test_the_yaml_values_still_reach_the_typed_config():
    # the thesis's DDPG (4.2.1) and the robot's camera come from their YAML files, not from a dataclass
    c = schema.to_object(compose_config("train_rl", ["state=gt"]), schema.TrainRlConfig)
    assert (c.rl.rho, c.rl.lr_critic, c.rl.lr_actor, c.rl.episodes, c.rl.noise.theta) == (0.995, 1e-3, 1e-4, 250, 0.35)
    assert (c.robot.camera.width_px, c.robot.camera.height_px, c.robot.camera.hfov_deg) == (32, 24, 62.2)


@pytest.mark.parametrize("state", ["gt", "gt_pose", "gt_position_velocity"])
def test_a_ground_truth_run_has_no_prior_set_and_no_encoder(state: str):
    cfg = compose_config("train_rl", [f"state={state}"])
    assert "priors" not in cfg and "encoder" not in cfg
    assert schema.train_rl_schema(cfg) is schema.TrainRlConfig
    # and a sweep's ground-truth job runs train-rl with the same config (a matrix of gt and srl jobs keeps its
    # priors.* keys for the srl ones)
    job = compose_config("sweep", [f"state={state}", "priors=set4", "priors.epochs=3"])
    assert job.priors.name == "set4"
    train_rl = stage_config("train_rl", job)
    assert "priors" not in train_rl and "encoder" not in train_rl
    if state == "gt":  # (the other two are the pendulum's, for a gym task)
        schema.validate_train_rl(schema.to_object(train_rl, schema.train_rl_schema(train_rl)))


def test_train_rl_cfg_job_under_the_ground_truth_shows_no_prior_set_or_encoder(srl, tmp_path):
    proc = srl("train-rl", "state=gt", "--cfg", "job", cwd=tmp_path)
    top = {line.split(":")[0] for line in proc.stdout.splitlines() if line and not line.startswith(" ")}
    assert proc.returncode == 0 and {"env", "rl", "state"} <= top, proc.stderr
    assert not top & {"priors", "encoder"}, top


def test_a_learned_state_keeps_its_prior_set_and_encoder():
    cfg = compose_config("train_rl", ["state=srl", "priors=set4", "encoder=late_fusion"])
    assert (cfg.priors.name, cfg.encoder.name) == ("set4", "late_fusion")
    assert isinstance(schema.to_object(cfg, schema.train_rl_schema(cfg)), schema.LearnedStateRlConfig)
    train_rl = stage_config("train_rl", compose_config("sweep", ["priors=set4"]))
    assert (train_rl.priors.name, train_rl.encoder.name) == ("set4", "early_fusion")


def test_every_learned_state_and_no_ground_truth_one_names_a_train_srl_run():
    states = {p.stem: compose_config("train_rl", [f"state={p.stem}"]).state.source
              for p in (Path(conf_dir()) / "state").glob("*.yaml")}
    needs = {p.stem for p in (Path(conf_dir()) / "state_needs").glob("*.yaml")}
    assert needs == {name for name, source in states.items() if source != "gt"}, sorted(needs)
    for name in needs:  # and each composes with the prior set and encoder train-srl's defaults name
        cfg = compose_config("train_rl", [f"state={name}"])
        assert (cfg.priors.name, cfg.encoder.name) == ("set3", "early_fusion"), name


@pytest.mark.parametrize("key", ["priors.epochs=1", "priors=set1", "encoder.width=8"])
def test_a_prior_set_or_encoder_key_under_the_ground_truth_is_refused_in_one_line(srl, tmp_path, key):
    proc = srl("train-rl", "state=gt", key, cwd=tmp_path)
    assert proc.returncode == 2 and "a ground-truth state reads no prior set and no encoder" in proc.stderr, \
        proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and not list(tmp_path.iterdir()), proc.stderr


def test_size_quick_reduces_every_stage_and_the_sweep_and_thesis_is_each_files_own():
    quick = {"collect": ("samples", 10000), "train_srl": ("priors.epochs", 10), "sweep": ("collect.samples", 10000)}
    for command, (key, value) in quick.items():
        assert OmegaConf.select(compose_config(command, ["size=quick"]), key) == value, command
        assert OmegaConf.select(compose_config(command, ["size=thesis"]), key) == \
            OmegaConf.select(compose_config(command, []), key) != value, command
    assert compose_config("sweep", ["size=quick"]).priors.epochs == 10
    assert compose_config("sweep", ["size=quick"]).plot.tsne_samples == 1500
    assert compose_config("train_rl", ["state=srl", "size=quick"]).priors.epochs == 10  # finds the quick encoder
