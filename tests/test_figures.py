"""The thesis figures: each writes a readable PNG, labels its axes and colour, and handles its edge cases."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from threadpoolctl import threadpool_limits

from srlcli.plots import figures, save_figure

PNG = b"\x89PNG\r\n\x1a\n"
N = 400


@pytest.fixture(scope="module")
def data() -> dict[str, np.ndarray]:
    """A small_square-like dataset: poses inside the walls (±1.25 m), states = a fixed linear map of
    (x, y, cos theta, sin theta) plus noise, reward = -distance to the target (0.6, 0.6)."""
    rng = np.random.default_rng(7)
    pose = np.column_stack([rng.uniform(-1.15, 1.15, N), rng.uniform(-1.15, 1.15, N), rng.uniform(-np.pi, np.pi, N)])
    features = np.column_stack([pose[:, 0], pose[:, 1], np.cos(pose[:, 2]), np.sin(pose[:, 2])])
    states = (features @ rng.normal(size=(4, 5)) + 0.05 * rng.normal(size=(N, 5))).astype(np.float32)
    reward = -np.hypot(pose[:, 0] - 0.6, pose[:, 1] - 0.6)
    near_wall = 1.25 - np.abs(pose[:, :2]).max(axis=1) < 0.25
    episode = np.repeat(np.arange(N // 40), 40)
    return {"pose": pose, "states": states, "reward": reward, "near_wall": near_wall, "episode": episode}


@pytest.fixture
def one_thread():
    """t-SNE's OpenMP threads crawl on a busy machine (the result does not depend on their number)."""
    with threadpool_limits(1):
        yield


@pytest.fixture
def captured(monkeypatch) -> list[Figure]:
    """The figures the module saves, kept for inspection (they are still written by the real save_figure)."""
    figs: list[Figure] = []

    def _save(fig: Figure, path: Path) -> None:
        figs.append(fig)
        save_figure(fig, path)

    monkeypatch.setattr(figures, "save_figure", _save)
    return figs


def assert_png(path: Path) -> None:
    data = path.read_bytes()
    assert data.startswith(PNG)
    assert len(data) > 5_000, f"{path.name} is only {len(data)} bytes"


def colorbar_labels(fig: Figure) -> list[str]:
    return [ax.get_ylabel() for ax in fig.axes if ax.get_label() == "<colorbar>"]


@pytest.mark.parametrize("name", ["small_square", "l_shape", "large_square"])
def test_room_maps(room, data, tmp_path, captured, name):
    env = room(name)
    figures.positions_by_reward(data["pose"], data["reward"], env, "reward", tmp_path / "reward.png")
    figures.visited_positions(data["pose"], data["episode"], env, "visited", tmp_path / "visited.png")
    figures.q_value_map(data["pose"], data["reward"] * 3, env, "q", tmp_path / "q.png")
    for file in ("reward.png", "visited.png", "q.png"):
        assert_png(tmp_path / file)
    assert [fig.get_suptitle() for fig in captured] == ["reward", "visited", "q"]
    assert [colorbar_labels(fig) for fig in captured] == [["reward"], ["episode"], ["Q-value"]]
    assert captured[0].axes[0].get_xlabel() == "x [m]" and captured[0].axes[0].get_ylabel() == "y [m]"


def png_size(path: Path) -> tuple[int, int]:
    header = path.read_bytes()[16:24]
    return int.from_bytes(header[:4], "big"), int.from_bytes(header[4:], "big")


def test_a_room_map_takes_the_rooms_proportions(room, data, tmp_path):
    """A room twice as wide as deep gets a low map, not a square one with a band of white above the room."""
    square = room("small_square")
    wide = dataclasses.replace(square, walls=[dataclasses.replace(w, start=[2 * w.start[0], w.start[1]],
                                                                  end=[2 * w.end[0], w.end[1]]) for w in square.walls])
    for env, name in ((square, "square.png"), (wide, "wide.png")):
        figures.visited_positions(data["pose"], data["episode"], env, "visited", tmp_path / name)
    (sw, sh), (ww, wh) = png_size(tmp_path / "square.png"), png_size(tmp_path / "wide.png")
    assert 0.8 < sh / sw < 1.2 and wh / ww < 0.7, ((sw, sh), (ww, wh))


def test_state_projection(data, tmp_path, captured):
    figures.state_projection(data["states"], data["reward"], "projection", tmp_path / "pca.png")
    assert_png(tmp_path / "pca.png")
    fig = captured[0]
    assert fig.get_suptitle() == "projection"
    assert colorbar_labels(fig) == ["reward"]
    flat, cube = fig.axes[0], fig.axes[1]
    assert flat.get_xlabel().startswith("PC1 (") and flat.get_xlabel().endswith("%)")
    assert cube.name == "3d" and cube.get_zlabel().startswith("PC3 (")


def test_state_projection_of_two_dimensional_states(data, tmp_path, captured):
    figures.state_projection(data["pose"][:, :2], data["reward"], "2-D", tmp_path / "pca2.png")
    assert_png(tmp_path / "pca2.png")
    assert all(ax.name != "3d" for ax in captured[0].axes)
    with pytest.raises(ValueError):
        figures.state_projection(data["pose"][:, :1], data["reward"], "1-D", tmp_path / "pca1.png")


def test_state_tsne_is_deterministic(data, tmp_path, one_thread):
    figures.state_tsne(data["states"], data["reward"], "t-SNE", tmp_path / "a.png", samples=250, seed=3)
    figures.state_tsne(data["states"], data["reward"], "t-SNE", tmp_path / "b.png", samples=250, seed=3)
    assert_png(tmp_path / "a.png")
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_tsne_embedding_subsamples_without_replacement(data, one_thread):
    picks, embedding = figures.tsne_embedding(data["states"], samples=120, seed=1)
    again_picks, again = figures.tsne_embedding(data["states"], samples=120, seed=1)
    assert len(np.unique(picks)) == 120 and embedding.shape == (120, 2)
    np.testing.assert_array_equal(picks, again_picks)
    np.testing.assert_array_equal(embedding, again)
    other, _ = figures.tsne_embedding(data["states"], samples=120, seed=2)
    assert not np.array_equal(picks, other)
    all_picks, _ = figures.tsne_embedding(data["states"][:20], samples=3000, seed=0)  # fewer states than samples
    np.testing.assert_array_equal(all_picks, np.arange(20))


def test_explained_variance(tmp_path, captured):
    figures.explained_variance(np.array([0.45, 0.3, 0.15, 0.07, 0.03]), "variance", tmp_path / "var.png")
    assert_png(tmp_path / "var.png")
    ax = captured[0].axes[0]
    assert ax.get_ylim() == (0.0, 1.0)
    assert ax.get_xlabel() == "principal component" and ax.get_ylabel() == "explained variance ratio"


def test_near_wall_projection(data, tmp_path, captured):
    assert 20 < data["near_wall"].sum() < N
    figures.near_wall_projection(data["states"], data["reward"], data["near_wall"], "near wall", tmp_path / "w.png")
    assert_png(tmp_path / "w.png")
    assert colorbar_labels(captured[0]) == ["reward"]
    assert captured[0].axes[0].get_xlabel().startswith("near-wall PC1 (")
    with pytest.raises(ValueError, match="no near-wall samples to plot"):
        figures.near_wall_projection(data["states"], data["reward"], np.zeros(N, bool), "none", tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()


def test_runs_band(tmp_path, captured):
    rng = np.random.default_rng(0)
    curve = np.linspace(-50, 80, 200)
    groups = {"srl": [curve + 10 * rng.normal(size=200), curve[:150] + 10 * rng.normal(size=150),
                      curve[:180] + 10 * rng.normal(size=180)],
              "ground truth": [curve + 20 + 5 * rng.normal(size=200)]}
    figures.runs_band(groups, "cumulative reward", "runs", tmp_path / "runs.png", window=10)
    assert_png(tmp_path / "runs.png")
    ax = captured[0].axes[0]
    lines = ax.get_lines()
    assert [len(line.get_xdata()) for line in lines] == [150, 200]  # each group cut to its shortest run
    assert [text.get_text() for text in ax.get_legend().get_texts()] == ["srl (3 seeds)", "ground truth (1 seed)"]
    assert len(ax.collections) == 1  # one band: none for the single-seed group
    assert ax.get_xlabel() == "episode"
    with pytest.raises(ValueError, match="nothing to plot: no runs given"):
        figures.runs_band({}, "reward", "empty", tmp_path / "empty.png")


def test_missing_folder_is_not_created(data, tmp_path):
    target = tmp_path / "missing" / "fig.png"
    with pytest.raises(FileNotFoundError):
        figures.explained_variance(np.array([0.6, 0.4]), "variance", target)
    assert not target.parent.exists()
