"""precision=auto|fp32|bf16: what is chosen and why, what runs in bfloat16, and that it keeps what the priors
need (the state, its small step-to-step differences, the loss and its gradient) close to float32."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch
from test_train_srl import FAST, prior_set

from srlcli.errors import ConfigError
from srlcli.runtime import resolve_precision
from srlcli.srl.checkpoint import read_checkpoint
from srlcli.srl.encoders import ObservationSpec, build_encoder
from srlcli.srl.trainer import PriorLoss, SrlData

CPU = torch.device("cpu")
pytestmark = pytest.mark.xdist_group("dataset_workspace")  # test_train_srl's real 800-sample dataset


def test_fp32_and_bf16_are_taken_as_asked():
    assert resolve_precision("fp32", CPU).dtype is None
    chosen = resolve_precision("bf16", CPU)
    assert chosen.name == "bf16" and chosen.dtype is torch.bfloat16 and "asked" in chosen.reason


def test_auto_follows_the_cpus_bfloat16_units(monkeypatch):
    import srlcli.runtime as runtime

    monkeypatch.setattr(runtime, "_cpu_flags", lambda: {"avx2", "amx_bf16"})
    with_units = resolve_precision("auto", CPU)
    assert with_units.dtype is torch.bfloat16 and "amx_bf16" in with_units.reason
    monkeypatch.setattr(runtime, "_cpu_flags", lambda: {"avx2", "avx512f"})
    without = resolve_precision("auto", CPU)
    assert without.dtype is None and "neither AMX nor AVX512-BF16" in without.reason


def test_auto_keeps_one_observation_at_a_time_in_float32():
    chosen = resolve_precision("auto", CPU, one_at_a_time=True)
    assert chosen.dtype is None and "one observation at a time" in chosen.reason
    assert resolve_precision("bf16", CPU, one_at_a_time=True).dtype is torch.bfloat16  # asked is asked


def test_an_unknown_precision_is_refused():
    with pytest.raises(ConfigError, match="precision=fp16"):
        resolve_precision("fp16", CPU)


@pytest.fixture(scope="module")
def data(dataset_workspace) -> SrlData:
    from srlcli.data.dataset import load_dataset

    arrays = load_dataset(dataset_workspace / "outputs/small_square/data/train.npz").arrays
    return SrlData.from_arrays(arrays, CPU)


@pytest.mark.parametrize("arch", ["early_fusion", "late_fusion"])
def test_only_the_conv_streams_run_in_bfloat16(data, arch):
    torch.manual_seed(0)
    encoder = build_encoder(arch, ObservationSpec((24, 32, 3), 40, 3.5)).set_precision(torch.bfloat16)
    seen = {}
    encoder.camera_stream[0].register_forward_hook(lambda m, i, o: seen.update(conv=o.dtype))
    last = encoder.fusion[-1] if isinstance(encoder.fusion, torch.nn.Sequential) else encoder.fusion
    last.register_forward_hook(lambda m, i, o: seen.update(state_in=i[0].dtype))
    state = encoder.eval()(data.observations(torch.arange(16)))
    assert seen["conv"] == torch.bfloat16
    assert seen["state_in"] == torch.float32 and state.dtype == torch.float32


def _states(encoder, data, index):
    with torch.no_grad():
        return encoder(data.observations(index)), encoder(data.observations(index + 1))


def test_bf16_keeps_the_small_state_differences_better_than_a_bf16_state(data):
    """The priors work on s_{t+1} - s_t, which is small against s itself: rounding the state to bfloat16
    loses much of it; bfloat16 streams under a float32 head lose far less."""
    torch.manual_seed(0)
    encoder = build_encoder("early_fusion", ObservationSpec((24, 32, 3), 40, 3.5)).eval()
    index = torch.as_tensor(data.memory.candidates[:256])
    s, s_next = _states(encoder, data, index)
    b, b_next = _states(copy.deepcopy(encoder).set_precision(torch.bfloat16), data, index)
    ds = s_next - s
    assert float(ds.norm(dim=1).mean()) < 0.05 * float(s.norm(dim=1).mean())  # the differences are small
    ours = float(((b_next - b) - ds).norm() / ds.norm())
    rounded = float(((s_next.bfloat16().float() - s.bfloat16().float()) - ds).norm() / ds.norm())
    assert ours < 0.5 * rounded
    assert ours < 0.2


def test_bf16_prior_loss_and_gradient_match_float32(data):
    torch.manual_seed(0)
    encoder = build_encoder("early_fusion", ObservationSpec((24, 32, 3), 40, 3.5))
    priors = prior_set("set3")
    anchors = np.random.default_rng(4).choice(data.memory.candidates, 64, replace=False)
    out = {}
    for name, dtype in (("fp32", None), ("bf16", torch.bfloat16)):
        e = copy.deepcopy(encoder).set_precision(dtype)
        loss_fn = PriorLoss(priors, data, np.random.default_rng(3))
        torch.manual_seed(1)  # the same output noise
        loss, values = loss_fn(e, anchors, loss_fn.partners(anchors)[0])
        assert loss.dtype == torch.float32 and all(v.dtype == torch.float32 for v in values.values())
        loss.backward()
        out[name] = (float(loss.detach()), torch.cat([p.grad.flatten() for p in e.parameters()]))
    assert out["bf16"][0] == pytest.approx(out["fp32"][0], rel=0.02)
    assert float(torch.nn.functional.cosine_similarity(out["bf16"][1], out["fp32"][1], dim=0)) > 0.98


@pytest.mark.slow
def test_train_srl_records_the_precision_and_auto_names_the_same_run_as_its_choice(srl, dataset_workspace):
    run = "precision-check"
    small = ("priors.epochs=1", "priors.batch_size=32", "max_samples=300")  # bf16 is emulated on most CPUs: slow
    proc = srl("train-srl", *small, f"run={run}", "precision=bf16", cwd=dataset_workspace)
    assert proc.returncode == 0, proc.stderr
    assert "precision bf16: precision=bf16 asked" in proc.stderr
    run_dir = dataset_workspace / "outputs/small_square/srl" / run
    payload = read_checkpoint(run_dir / "encoder.pt")
    assert payload["precision"]["name"] == "bf16" and payload["config"]["precision"] == "bf16"
    assert (run_dir / "config.yaml").read_text().startswith("# precision bf16:")
    again = srl("train-srl", *small, f"run={run}", "precision=fp32", cwd=dataset_workspace)
    assert again.returncode == 2 and "precision: 'bf16' -> 'fp32'" in again.stderr
    if resolve_precision("auto", CPU).name == "bf16":  # on this machine auto is bf16: the same run
        same = srl("train-srl", *small, f"run={run}", cwd=dataset_workspace)
        assert same.returncode == 0 and "nothing to do" in same.stderr


def test_a_bad_precision_is_one_line_with_exit_2(srl, dataset_workspace):
    proc = srl("train-srl", *FAST, "run=bad-precision", "precision=half", cwd=dataset_workspace)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "precision" in proc.stderr
    assert not (dataset_workspace / "outputs/small_square/srl/bad-precision").exists()
