"""Progress off a terminal: sparse whole lines with the rate and the time left, not one a step."""

from __future__ import annotations

from srlcli.progress import PlainProgress


def test_plain_progress_prints_a_line_every_so_many_steps_and_at_the_end(capsys):
    bar = PlainProgress("train-rl", 250, "episodes", 12)
    for n in range(1, 251):
        bar.update(0, completed=n, status=f"hits {n % 10}/10")
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 250 // 12 + 1 and lines[-1].startswith("train-rl: 250/250 episodes (")
    assert "eta" in lines[0] and "episodes/s" in lines[0] and "eta" not in lines[-1]


def test_a_slow_step_still_shows_the_job_alive(capsys, monkeypatch):
    clock = iter(float(t) for t in range(0, 10_000, 61))  # every step takes 61 s
    monkeypatch.setattr("srlcli.progress.time.perf_counter", lambda: next(clock))
    bar = PlainProgress("train-srl", 1000, "steps", 500)
    for n in range(1, 4):
        bar.update(0, completed=n)
    assert len(capsys.readouterr().err.splitlines()) == 3  # one a step: each came after a minute of silence


def test_a_resumed_run_counts_its_rate_and_time_left_from_the_steps_since_it_resumed(capsys, monkeypatch):
    now = [0.0]
    monkeypatch.setattr("srlcli.progress.time.perf_counter", lambda: now[0])
    bar = PlainProgress("train-srl", 2240, "steps", 112, done=1904)  # resumed after 17 epochs of 112 steps
    for n in range(1905, 2017):
        now[0] += 2.0  # every step takes 2 s
        bar.update(0, completed=n)
    line = capsys.readouterr().err.splitlines()[-1]
    assert line.startswith("train-srl: 2016/2240 steps (224 s, 0.5 steps/s, eta 448 s)"), line


def test_train_rl_off_a_terminal_prints_one_line_a_twentieth_of_its_episodes(srl, tmp_path):
    proc = srl("train-rl", "rl.episodes=60", "env.max_steps=10", "rl.batch_size=8", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    progress = [line for line in proc.stderr.splitlines() if line.startswith("train-rl small_square gt: ")]
    assert len(progress) == 20 and progress[-1].startswith("train-rl small_square gt: 60/60 episodes"), progress
