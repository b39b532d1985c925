"""A run's life, owned in one place: its names and folders (``layout``), its identity and provenance
(``identity``), what to do with a folder that holds one already (``existing``), its files written safely
(``files``), its sweep record and the archive's entries (``records``), adding to the archive and asking it which
runs it holds (``archive``), and reading a finished run (``finished``, imported by name: it loads encoders). The
stages ask this package; nothing else builds or reads a run's name.
"""

from srlcli.files import atomic_write, ensure_writable_dir, file_lock, file_sha256
from srlcli.runs.existing import Decision, Found, decide
from srlcli.runs.identity import (
    config_diff,
    config_identity,
    flatten,
    git_commit,
    identity_digest,
    machine,
    provenance,
    run_config,
)
from srlcli.runs.layout import (
    CALIBRATE_FILES,
    REPORT_FILES,
    RL_FILES,
    SRL_FILES,
    SWEEP_FILES,
    beside_run_name,
    calibrate_dir,
    compare_dir,
    compare_run_name,
    dataset_config_path,
    dataset_path,
    dataset_preview_path,
    env_dir,
    learner_seed,
    register_resolvers,
    report_dir,
    rl_run_dir,
    rl_run_name,
    rl_run_on,
    srl_run_dir,
    srl_run_name,
    sweep_job_dirs,
    tracked_run_name,
)

__all__ = [
    "CALIBRATE_FILES", "REPORT_FILES", "RL_FILES", "SRL_FILES", "SWEEP_FILES", "Decision", "Found",
    "atomic_write", "beside_run_name", "calibrate_dir", "compare_dir", "compare_run_name", "config_diff",
    "config_identity", "dataset_config_path", "dataset_path", "dataset_preview_path", "decide",
    "ensure_writable_dir", "env_dir", "file_lock", "file_sha256", "flatten", "git_commit", "identity_digest",
    "learner_seed", "machine", "provenance", "register_resolvers", "report_dir", "rl_run_dir", "rl_run_name",
    "rl_run_on", "run_config", "srl_run_dir", "srl_run_name", "sweep_job_dirs", "tracked_run_name",
]
