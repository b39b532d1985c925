"""Metrics computed from artefacts (no plotting here)."""
