"""The state DDPG sees is put together in one place (srlcli.rl.state.build_state): train-rl builds it from its
config, saves its StateSpec in actor.pt, and a replayed actor rebuilds the same state from there."""

from __future__ import annotations

import ast
import io
from pathlib import Path

import numpy as np
import pytest
import torch

import srlcli
from srlcli.rl.state import EncoderRecord, StateSpec, build_state

PACKAGE_DIR = Path(srlcli.__file__).parent
# the state's parts: a source, several side by side, and what wraps one
STATE_PARTS = {"GroundTruthState", "EncoderState", "JoinedState", "StandardizedState", "VelocityState",
               "AugmentedState", "wrapped_state"}


def _called_names(path: Path) -> set[str]:
    """The names of everything ``path`` calls, plain (``f(...)``) or as an attribute (``m.f(...)``)."""
    called = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Call):
            func = node.func
            called.add(func.id if isinstance(func, ast.Name) else getattr(func, "attr", ""))
    return called


@pytest.mark.parametrize("path", sorted(PACKAGE_DIR.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE_DIR)))
def test_only_the_state_module_puts_a_state_together(path: Path):
    if path == PACKAGE_DIR / "rl" / "state.py":
        return
    reached = sorted(_called_names(path) & STATE_PARTS)
    assert not reached, f"srlcli/{path.relative_to(PACKAGE_DIR)} builds a state itself ({', '.join(reached)}); " \
                        "call srlcli.rl.state.build_state with a StateSpec"


def test_the_state_module_is_where_the_check_looks():
    # The test above checks what it finds: a renamed part would pass it silently.
    from srlcli.rl import state

    assert all(hasattr(state, name) for name in STATE_PARTS)
    assert {"GroundTruthState", "EncoderState", "JoinedState", "wrapped_state"} <= \
        _called_names(PACKAGE_DIR / "rl" / "state.py")


def test_a_state_spec_survives_actor_pt_whole():
    spec = StateSpec("srl", ground_truth=None, append=("target", "previous_action"), velocity=True,
                     velocity_scale=20.0, velocity_lag=3, standardize=((0.5, -1.0), (2.0, 1.0)),
                     encoder=EncoderRecord("outputs/a/encoder.pt", "ab", "window", "fp32"),
                     beside=EncoderRecord("outputs/b/encoder.pt", "cd"))
    buffer = io.BytesIO()
    torch.save({"state": spec.to_dict()}, buffer)  # actor.pt is read with weights_only=True
    buffer.seek(0)
    assert StateSpec.from_dict(torch.load(buffer, weights_only=True)["state"]) == spec
    gt = StateSpec("gt", "sincos", ("cos_theta", "sin_theta"), ("sin_theta",))
    assert StateSpec.from_dict(gt.to_dict()) == gt


def test_the_built_state_is_wrapped_in_the_order_ddpg_sees_it():
    spec = StateSpec("gt", ground_truth=("x_r", "theta_r"), append=("previous_action",), velocity=True,
                     velocity_scale=2.0)
    state = build_state(spec)
    assert (state.dim, state.needs_camera) == (2 + 2 + 2, False)
    first = {"pose": np.array([1.0, -0.5, 0.25]), "target": np.array([0.8, 0.7]), "action": np.zeros(2)}
    second = {"pose": np.array([1.5, -0.5, 0.75]), "target": np.array([0.8, 0.7]), "action": np.array([0.1, -0.2])}
    np.testing.assert_allclose(state({}, first), [1.0, 0.25, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(state({}, second), [1.5, 0.75, 1.0, 1.0, 0.1, -0.2], rtol=1e-6)


# ---- a real run: the state train-rl trained on against the one a replayed actor.pt rebuilds ----

TINY = ("rl.episodes=2", "env.max_steps=10", "rl.batch_size=8", "checkpoint_every=2", "rl.evaluation.episodes=0")


def _save_random_encoder(run_dir: Path, seed: int) -> None:
    """An untrained early-fusion encoder as train-srl saves one, with states.npz beside it (state.standardize)."""
    from srlcli.config import compose_config
    from srlcli.schema import LearnedStateRlConfig, to_object
    from srlcli.srl.checkpoint import save_encoder
    from srlcli.srl.encoders import ObservationSpec, build_encoder, encoder_options

    c = to_object(compose_config("train_rl", ["state=srl"]), LearnedStateRlConfig)
    torch.manual_seed(seed)
    spec = ObservationSpec((c.robot.camera.height_px, c.robot.camera.width_px, 3), c.robot.lidar.num_beams,
                           c.robot.lidar.max_range_m)
    options = encoder_options({"state_dim": c.encoder.state_dim, "camera_channels": list(c.encoder.camera_channels),
                               "lidar_channels": list(c.encoder.lidar_channels),
                               "stream_width": c.encoder.stream_width, "hidden": list(c.encoder.hidden)})
    run_dir.mkdir(parents=True)
    save_encoder(run_dir / "encoder.pt", build_encoder(c.encoder.arch, spec, **options),
                 {"arch": c.encoder.arch, **options}, {"env": c.env.name})
    states = np.random.default_rng(seed).normal(0.5, 2.0, (50, c.encoder.state_dim)).astype(np.float32)
    np.savez(run_dir / "states.npz", states=states, dataset_sha256="none")


def _observations(n: int) -> list[tuple[dict, dict]]:
    rng = np.random.default_rng(7)
    return [({"camera": rng.integers(0, 256, (24, 32, 3), dtype=np.uint8),
              "lidar": rng.uniform(0.12, 3.5, 40).astype(np.float32)},
             {"pose": rng.uniform(-1, 1, 3), "target": rng.uniform(-1, 1, 2), "action": rng.uniform(-0.1, 0.1, 2)})
            for _ in range(n)]


def _trained_and_replayed(tmp_path: Path, monkeypatch, overrides: tuple[str, ...]):
    """(the state train-rl built and trained on, the ActorPolicy of its actor.pt) for ``overrides``."""
    from srlcli import train_rl
    from srlcli.config import compose_config
    from srlcli.rl.policy import ActorPolicy

    monkeypatch.chdir(tmp_path)
    built, real_build_state = [], train_rl.build_state

    def build_state(*args, **kwargs):
        built.append(real_build_state(*args, **kwargs))
        return built[-1]

    monkeypatch.setattr(train_rl, "build_state", build_state)
    result = train_rl.run(compose_config("train_rl", [*TINY, *overrides]))
    assert result.ok and result.metrics["episodes"] == 2 and len(built) == 1
    return built[0], ActorPolicy(result.run / "actor.pt", "small_square", np.random.default_rng(0))


def _assert_same_states(trained, replayed, observations) -> None:
    assert trained.dim == replayed.dim
    for state in (trained, replayed):
        state.reset()
    for obs, info in observations:
        np.testing.assert_array_equal(trained(obs, info), replayed(obs, info))


@pytest.mark.slow
def test_a_ground_truth_actor_replays_the_state_it_trained_on(tmp_path, monkeypatch):
    trained, policy = _trained_and_replayed(tmp_path, monkeypatch, (
        "state=gt", "state.heading=sincos", "state.tag=gt-sincos", "state.velocity=true", "state.velocity_lag=2",
        "state.append=[previous_action]"))
    assert trained.dim == 2 * 6 + 2
    _assert_same_states(trained, policy.state, _observations(5))


@pytest.mark.slow
@pytest.mark.parametrize("overrides", [
    ("state=srl_beside", "state.velocity=true", "state.velocity_scale=4.0", "state.append=[target,previous_action]"),
    ("state=srl_standardized", "state.append=[previous_action]"),
], ids=["beside-velocity-append", "standardized"])
def test_a_learned_state_actor_replays_the_state_it_trained_on(tmp_path, monkeypatch, overrides):
    _save_random_encoder(tmp_path / "outputs/small_square/srl/set3-early_fusion-seed0", seed=3)
    trained, policy = _trained_and_replayed(tmp_path, monkeypatch, overrides)
    _assert_same_states(trained, policy.state, _observations(5))


@pytest.mark.slow
def test_an_actor_pt_without_its_state_spec_is_read_as_before(tmp_path, monkeypatch):
    from srlcli.rl.policy import ActorPolicy
    from srlcli.torchio import load_payload, save_payload

    _save_random_encoder(tmp_path / "outputs/small_square/srl/set3-early_fusion-seed0", seed=4)
    trained, policy = _trained_and_replayed(tmp_path, monkeypatch, (
        "state=srl_standardized", "state.velocity=true", "state.append=[target]"))
    actor = tmp_path / "outputs/small_square/rl/set3-early_fusion-standardized-target0-seed0/actor.pt"
    payload = load_payload(actor, "actor", "")
    del payload["state"]  # as train-rl wrote it before actors saved their StateSpec
    save_payload(actor, payload)
    old = ActorPolicy(actor, "small_square", np.random.default_rng(0))
    _assert_same_states(trained, old.state, _observations(5))
    _assert_same_states(policy.state, old.state, _observations(5))
