"""Errors that library code raises; only the CLI turns them into messages and exit codes."""


class SrlError(Exception):
    """Bad input the user can fix: the message names the problem and the fix (CLI exit code 2)."""


class ConfigError(SrlError):
    """A config value that is out of range or inconsistent with another."""


class ArtefactError(SrlError):
    """A missing, stale or mismatched artefact (dataset, checkpoint) or an unwritable output folder."""


class TrackerError(SrlError):
    """An experiment tracker (logger=tensorboard, logger=mlflow) that cannot be reached or written."""


class SweepJobFailed(SrlError):
    """One sweep job failed; its record holds the reason and its folder the log."""
