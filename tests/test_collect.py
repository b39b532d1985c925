"""`srl collect` run as a user runs it: the dataset it writes, reruns, and every kind of bad input."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from srlcli.data.dataset import FIELDS, SCHEMA_VERSION, load_dataset, save_dataset
from srlcli.errors import ArtefactError

SMALL = ("samples=300", "preview_frames=3")
COLLECTED = pytest.mark.xdist_group("collected")  # the tests of the shared dataset: one worker collects it


def data_dir(tmp_path: Path, room: str = "small_square") -> Path:
    return tmp_path / "outputs" / room / "data"


@pytest.fixture(scope="module")
def collected(tmp_path_factory, srl) -> Path:
    """One small dataset shared by the read-only tests below."""
    cwd = tmp_path_factory.mktemp("collect")
    proc = srl("collect", *SMALL, cwd=cwd)
    assert proc.returncode == 0, proc.stderr
    return data_dir(cwd) / "train.npz"


@COLLECTED
def test_collect_writes_dataset_config_and_preview(collected: Path):
    ds = load_dataset(collected)
    assert len(ds) == 300
    for name, (dtype, _) in FIELDS.items():
        assert ds[name].dtype == np.dtype(dtype), name
        assert ds[name].shape[0] == 300, name
    assert ds["camera"].shape[1:] == (24, 32, 3)
    assert ds["lidar"].shape[1:] == (40,)
    assert ds.meta["schema_version"] == SCHEMA_VERSION
    assert ds.meta["seed"] == 0 and ds.meta["config"]["samples"] == 300
    assert ds.meta["config"]["env"]["name"] == "small_square"
    assert {"srl_version", "git_commit", "created_utc"} <= set(ds.meta)
    assert collected.with_suffix(".yaml").read_text().startswith("env:")
    assert collected.with_suffix(".preview.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@COLLECTED
def test_dataset_episodes_rewards_and_actions_are_consistent(collected: Path):
    ds = load_dataset(collected)
    ends = np.flatnonzero(ds["episode_end"])
    assert ends[-1] == len(ds) - 1
    # The episode index steps up by one right after every episode end, and nowhere else.
    steps = np.flatnonzero(np.diff(ds["episode"]))
    np.testing.assert_array_equal(steps, ends[:-1])
    # terminal means collision or target (1, 2), only on episode ends, with reward -r_t or +r_t.
    terminal = ds["terminal"]
    assert not terminal[~ds["episode_end"]].any()
    np.testing.assert_array_equal(terminal, np.isin(ds["outcome"], (1, 2)))
    np.testing.assert_allclose(ds["reward"][ds["outcome"] == 1], -20.0)
    np.testing.assert_allclose(ds["reward"][ds["outcome"] == 2], 20.0)
    # Within an episode r_{t+1} is eq. 4.3 at the next pose: 1 - exp(0.5 * distance).
    inner = np.flatnonzero(~ds["episode_end"])
    dist = np.linalg.norm(ds["pose"][inner + 1, :2] - ds["target"][inner], axis=1)
    np.testing.assert_allclose(ds["reward"][inner], 1 - np.exp(0.5 * dist), atol=1e-4)
    # Actions stay inside Box([0, -0.2], [0.15, 0.2]) and OU noise actually explores both.
    a = ds["action"]
    assert a[:, 0].min() >= 0 and a[:, 0].max() <= 0.15 + 1e-7
    assert a[:, 1].min() >= -0.2 - 1e-7 and a[:, 1].max() <= 0.2 + 1e-7
    assert a[:, 0].std() > 0.02 and a[:, 1].std() > 0.05
    # Every episode starts from the room's start pose.
    starts = np.r_[0, ends[:-1] + 1]
    np.testing.assert_allclose(ds["pose"][starts], np.tile([-0.6, -0.6, 0.0], (len(starts), 1)), atol=1e-6)


@COLLECTED
def test_dataset_round_trips_through_save_and_load(collected: Path, tmp_path: Path):
    ds = load_dataset(collected)
    copy = tmp_path / "copy.npz"
    save_dataset(copy, ds.arrays, ds.meta)
    again = load_dataset(copy)
    for name in FIELDS:
        np.testing.assert_array_equal(again[name], ds[name])
    assert again.meta == ds.meta
    assert not list(tmp_path.glob(".*tmp*")), "temporary file left behind"


@COLLECTED
@pytest.mark.slow
def test_same_seed_gives_same_dataset_and_other_seed_differs(srl, collected: Path, tmp_path: Path):
    assert srl("collect", *SMALL, "name=again", cwd=tmp_path).returncode == 0
    assert srl("collect", *SMALL, "name=other", "seed=1", cwd=tmp_path).returncode == 0
    first, again = load_dataset(collected), load_dataset(data_dir(tmp_path) / "again.npz")
    other = load_dataset(data_dir(tmp_path) / "other.npz")
    for name in FIELDS:
        np.testing.assert_array_equal(again[name], first[name])
    assert not np.array_equal(other["action"], first["action"])


@pytest.mark.slow
def test_rerun_with_same_config_does_nothing_and_changed_config_refuses(srl, tmp_path: Path):
    assert srl("collect", *SMALL, cwd=tmp_path).returncode == 0
    npz = data_dir(tmp_path) / "train.npz"
    before = (npz.stat().st_mtime_ns, npz.read_bytes())
    same = srl("collect", *SMALL, cwd=tmp_path)
    assert same.returncode == 0 and "nothing to do" in same.stderr
    changed = srl("collect", "samples=200", "preview_frames=3", cwd=tmp_path)
    assert changed.returncode == 2
    assert "samples: 300 -> 200" in changed.stderr and "overwrite=true" in changed.stderr
    assert (npz.stat().st_mtime_ns, npz.read_bytes()) == before
    replaced = srl("collect", "samples=200", "preview_frames=3", "overwrite=true", cwd=tmp_path)
    assert replaced.returncode == 0
    assert len(load_dataset(npz)) == 200


@pytest.mark.slow
def test_a_second_collect_into_the_same_dataset_is_refused_while_the_first_runs(srl, tmp_path: Path):
    first = srl.start("collect", "samples=30000", "seed=0", cwd=tmp_path, stdout=subprocess.PIPE,
                      stderr=subprocess.PIPE, text=True,
                      preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 60
        while not (tmp_path / "outputs/small_square/data/.train.npz.lock").exists():
            assert first.poll() is None and time.monotonic() < deadline
            time.sleep(0.1)
        time.sleep(1.0)  # the file appears just before its lock is taken
        second = srl("collect", "samples=3000", "seed=1", cwd=tmp_path)
        assert first.poll() is None, "the first collect must still be running for this test to mean anything"
        assert second.returncode == 2 and "another srl process is making" in second.stderr, second.stderr
    finally:
        first.send_signal(signal.SIGINT)
        first.communicate(timeout=60)
    assert not (data_dir(tmp_path) / "train.npz").exists()  # neither wrote a dataset


@pytest.mark.slow
def test_multirun_collects_one_dataset_per_job(srl, tmp_path: Path):
    proc = srl("collect", "-m", "env=small_square,square_obstacle", "samples=100", "preview_frames=2", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert len(load_dataset(data_dir(tmp_path) / "train.npz")) == 100
    assert len(load_dataset(data_dir(tmp_path, "square_obstacle") / "train.npz")) == 100


def test_cfg_job_prints_config_without_collecting(srl, tmp_path: Path):
    proc = srl("collect", "env=large_square", "--cfg", "job", cwd=tmp_path)
    assert proc.returncode == 0
    assert "name: large_square" in proc.stdout and "v_max_mps: 0.25" in proc.stdout
    assert not (tmp_path / "outputs").exists()


@pytest.mark.parametrize(("args", "needle"), [
    (("env=no_such_room",), "unknown env 'no_such_room'; choose one of: detour, l_shape"),
    (("samplez=10",), "samplez"),
    (("env.action.v_max=0.1",), "env.action.v_max"),
    (("samples=many",), "samples"),
    (("samples=-5",), "samples=-5"),
    (("env.action.v_max_mps=0.3",), "env.action.v_max_mps=0.3 is out of range: must be in (0, robot.max_v_mps=0.26]"),
    (("robot.drive=flying",), "robot.drive"),
    (("env.target=3",), "env.target=3"),
    (("env.control_dt_s=2.0",), "env.control_dt_s"),
    # impossible rooms: every episode would end at its first step, or never reach the target
    (("env.start.x=1",), "env.start=(1, -0.6) is 0.20 m from env.walls[1], within robot.collision_distance_m"),
    (("env.start.x=1.22",), "is inside env.walls[1]"),
    (("env.start.x=10",), "env.start=(10, -0.6) is outside the walls of room 'small_square'"),
    (("env.targets=[[10.0,10.0]]",), "env.targets[0]=(10, 10) is outside the walls"),
    (("env=large_square_cones", "env.start.x=-1.0", "env.start.y=1.7"), "is inside env.blocks[0]"),
])
def test_bad_input_is_one_line_naming_the_key_with_exit_2(srl, tmp_path: Path, args, needle):
    proc = srl("collect", *args, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    message = proc.stderr.strip()
    assert "\n" not in message, message
    assert needle in message
    assert not (tmp_path / "outputs").exists()


def test_integer_coordinates_are_taken_and_non_numbers_refused(srl, tmp_path: Path):
    ok = srl("collect", "env.targets=[[1,1]]", "samples=50", "preview_frames=1", cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert load_dataset(data_dir(tmp_path) / "train.npz")["target"][0].tolist() == [1.0, 1.0]
    bad = srl("collect", "env.targets=[[1,north]]", "samples=50", "name=bad", cwd=tmp_path)
    assert bad.returncode == 2 and "env.targets[0]" in bad.stderr and "need [x, y]" in bad.stderr, bad.stderr


def test_misspelt_key_in_a_user_room_file_is_named(srl, tmp_path: Path):
    rooms = tmp_path / "myconf" / "env"
    rooms.mkdir(parents=True)
    (rooms / "my_room.yaml").write_text(
        "defaults:\n  - small_square\n  - _self_\nname: my_room\nwalls:\n"
        "  - {start: [0, 0], end: [1, 0], colour: [1, 0, 0]}\n")
    proc = srl("collect", f"hydra.searchpath=[file://{tmp_path / 'myconf'}]", "env=my_room", cwd=tmp_path)
    assert proc.returncode == 2
    assert "colour" in proc.stderr and "\n" not in proc.stderr.strip()


def test_user_room_file_is_found_through_the_search_path(srl, tmp_path: Path):
    rooms = tmp_path / "myconf" / "env"
    rooms.mkdir(parents=True)
    (rooms / "my_room.yaml").write_text("defaults:\n  - small_square\n  - _self_\nname: my_room\n"
                                        "start: {x: 0.0, y: 0.0, theta_rad: 1.0}\n")
    proc = srl("collect", f"hydra.searchpath=[file://{tmp_path / 'myconf'}]", "env=my_room", "samples=50",
               "preview_frames=2", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    ds = load_dataset(data_dir(tmp_path, "my_room") / "train.npz")
    np.testing.assert_allclose(ds["pose"][0], [0.0, 0.0, 1.0], atol=1e-6)


def test_unwritable_output_folder_is_reported_before_collecting(srl, tmp_path: Path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    start = time.perf_counter()
    proc = srl("collect", f"out_root={blocker}", cwd=tmp_path)
    assert proc.returncode == 2
    assert "cannot write to output folder" in proc.stderr and "out_root" in proc.stderr
    assert "\n" not in proc.stderr.strip()
    assert time.perf_counter() - start < 30, "it should fail before collecting 30000 samples"


def test_ctrl_c_leaves_no_partial_dataset(srl, tmp_path: Path):
    # A child started from a background job may inherit SIGINT as ignored; a user's Ctrl-C never is.
    proc = srl.start("collect", "samples=30000", cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                     text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    folder = data_dir(tmp_path)
    deadline = time.monotonic() + 60
    while not folder.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(1.0)  # well inside the collection loop
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert "interrupted" in err
    assert not folder.exists()  # the folder this collect made goes too: nothing of it is left


@COLLECTED
def test_reading_a_dataset_of_another_schema_is_refused(tmp_path: Path, collected: Path):
    old = tmp_path / "old.npz"
    with np.load(collected) as npz:
        payload = {k: npz[k] for k in npz.files}
    payload["schema_version"] = np.array(0)
    payload["meta"] = np.array(json.dumps({"schema_version": 0}))
    with open(old, "wb") as f:
        np.savez(f, **payload)
    with pytest.raises(ArtefactError, match="schema 0.*overwrite=true"):
        load_dataset(old)
    with pytest.raises(ArtefactError, match="run `srl collect`"):
        load_dataset(tmp_path / "missing.npz")


@pytest.mark.slow
def test_conf_and_urdf_ship_inside_the_wheel(srl, tmp_path: Path):
    repo = Path(__file__).resolve().parents[1]
    # pip builds in the source tree (build/, *.egg-info): from a copy, so no stale build/ of the checkout
    # leaks into the wheel and two test runs on one checkout (xdist, another session) never share one
    source = tmp_path / "source"
    for part in ("srlcli", "conf"):
        shutil.copytree(repo / part, source / part, ignore=shutil.ignore_patterns("__pycache__"))
    for part in ("pyproject.toml", "README.md"):
        shutil.copy2(repo / part, source / part)
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                            "-w", str(tmp_path / "dist"), str(source)], capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stderr
    wheel = next((tmp_path / "dist").glob("srlcli-*.whl"))
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "zipfile", "-e", str(wheel), str(site)], check=True)
    shipped = sorted(p.relative_to(repo / "conf").as_posix() for p in (repo / "conf").rglob("*.yaml"))
    in_wheel = sorted(p.relative_to(site / "srlcli" / "conf").as_posix()
                      for p in (site / "srlcli" / "conf").rglob("*.yaml"))
    assert in_wheel == shipped  # every config, nested ones (hydra/launcher/) included
    assert (site / "srlcli" / "sim" / "assets" / "turtlebot3_waffle_pi.urdf").exists()
    packages = sorted(p.parent.relative_to(repo).as_posix() for p in (repo / "srlcli").rglob("__init__.py"))
    for package in packages:
        assert (site / package / "__init__.py").exists(), f"{package} is missing from the wheel"
    # The unpacked wheel, not the checkout, answers: its conf/ composes a config.
    env = {**os.environ, "PYTHONPATH": str(site)}
    code = ("import srlcli.cli, srlcli.train_srl; from srlcli.paths import conf_dir; print(conf_dir());"
            "from srlcli.config import load_room; print(load_room('large_square').action.v_max_mps)")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    folder, v_max = out.stdout.split()
    assert Path(folder) == site / "srlcli" / "conf"
    assert math.isclose(float(v_max), 0.25)
    slurm = srl("sweep", "hydra/launcher=slurm", "--cfg", "hydra", cwd=tmp_path, env={"PYTHONPATH": str(site)})
    assert slurm.returncode == 0 and "SlurmLauncher" in slurm.stdout, slurm.stderr


def test_off_a_terminal_progress_is_a_few_whole_lines_with_the_rate_and_the_time_left(srl, tmp_path):
    proc = srl("collect", "samples=500", "preview_frames=1", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.startswith("collect small_square: ")]
    assert 2 <= len(lines) <= 11, lines  # every tenth of the samples and the end, not one line a sample
    assert all("samples/s" in line and "eta" in line for line in lines[:-1]), lines
    assert lines[-1].startswith("collect small_square: 500/500 samples") and "eta" not in lines[-1]
