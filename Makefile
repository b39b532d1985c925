# Set-up is part of every target: a fresh clone needs only `make run` or `make test`.
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.srl-installed
PYTHON ?= python3

.PHONY: install run test test-fast results bench lint clean

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@# The CPU build of torch first: an unpinned torch would pull a multi-GB CUDA build.
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -e ".[dev]"
	@touch $(STAMP)

install: $(STAMP)

# rliable (the guide's archive example, tested) in a Python of its own: it needs arch < 8, which does not import
# with the pandas 3 the package uses.
RLIABLE := .venv-rliable
$(RLIABLE)/.installed:
	@test -x $(RLIABLE)/bin/python || $(PYTHON) -m venv $(RLIABLE)
	$(RLIABLE)/bin/python -m pip install --quiet rliable "pandas<3"
	@touch $@

# The main job: the whole pipeline (collect, train-srl, train-rl, evaluate, plot) on the small square at
# reduced sizes, under outputs/quick/; it ends with its metrics table and the folders of its figures.
run: $(STAMP)
	$(VENV)/bin/srl sweep +experiment=quick
	@echo "srl is $(VENV)/bin/srl: 'source $(VENV)/bin/activate' puts it on your PATH. This run's files are under"
	@echo "outputs/quick/; continue from them with out_root=outputs/quick, e.g. srl train-rl state=srl rl=sac out_root=outputs/quick"

# The suite on two pytest-xdist workers (TEST_WORKERS=0: one process, no xdist). loadgroup keeps the tests
# of one expensive shared fixture (@pytest.mark.xdist_group) on one worker, so it is built once.
# test-fast leaves out the tests marked slow (whole stages, sweeps, pipelines): the edit loop.
# PYTEST_ARGS go last: `make test PYTEST_ARGS="tests/test_report.py -x"`.
# pytest exits 5 when it collected no tests: that is a broken suite, not a pass.
# The tests' `srl` runs fork from a server that has imported the stages once (tests/conftest.py);
# `SRL_TEST_SUBPROCESS=1 make test` starts the installed `srl` for every run instead.
# tests/test_slurm.py runs a sweep through a one-node Slurm it starts as root from Debian's slurm-wlm and munge
# (bash .ci/run installs them); where they are missing, or not as root, make test leaves it out and says so.
# TEST_ENV: each worker, and every `srl` a test runs, computes on one torch thread (two workers of two threads
# each oversubscribe two cores), and glibc keeps the big blocks freed every training step instead of handing them
# back to the kernel and faulting them in again. Neither changes a result; on 6 of the heaviest test files
# (train_srl, precision, pipeline, methods, ddpg, sac) they took 257 s -> 219 s (threads) -> 182 s (both).
TEST_WORKERS ?= 2
TEST_ENV ?= OMP_NUM_THREADS=1 MALLOC_MMAP_THRESHOLD_=1073741824 MALLOC_TRIM_THRESHOLD_=1073741824
SLURM_HERE := $(shell PATH="$$PATH:/usr/sbin:/sbin"; for d in munged slurmctld slurmd sbatch; do \
	command -v $$d >/dev/null || exit; done; [ "$$(id -u)" = 0 ] && echo yes)
SLURM_MISSING := make test: tests/test_slurm.py not run: it needs Slurm (slurmctld, slurmd, munged; apt-get install \
	slurm-wlm munge, as .ci/run does) and root
test:      TEST_SELECT := $(if $(SLURM_HERE),,--ignore=tests/test_slurm.py)
test:      SLURM_NOTE := $(if $(SLURM_HERE),,$(SLURM_MISSING))
test-fast: TEST_SELECT := -m "not slow"
test test-fast: $(STAMP) $(RLIABLE)/.installed
	@$(if $(SLURM_NOTE),echo "$(SLURM_NOTE)",:)
	@rc=0; $(TEST_ENV) $(PY) -m pytest -n $(TEST_WORKERS) --dist loadgroup $(TEST_SELECT) $(PYTEST_ARGS) || rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "pytest collected no tests: failing" >&2; exit 1; fi; exit $$rc

# Every results page made again from the archive (results/pages.yaml); `srl pages check=true` compares.
results: $(STAMP)
	$(VENV)/bin/srl pages

bench: $(STAMP)
	$(PY) bench/bench_env.py
	$(PY) bench/bench_gym.py
	$(PY) bench/bench_precision.py
	$(PY) bench/profile_srl.py
	$(PY) bench/bench_srl.py
	$(PY) bench/bench_recurrent.py
	$(PY) bench/bench_rl.py
	$(PY) bench/bench_sb3.py
	$(PY) bench/bench_sweep.py
	$(PY) bench/bench_allocator.py

lint: $(STAMP)
	$(VENV)/bin/ruff check srlcli tests bench

clean:
	rm -rf $(VENV) $(RLIABLE) build dist *.egg-info
