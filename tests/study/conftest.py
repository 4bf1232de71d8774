"""Fixtures of the study tests (builders in :mod:`study_builders`)."""

from __future__ import annotations

from pathlib import Path

import pytest
from study_builders import KB_MU, base_text, study_text


@pytest.fixture
def study_dir(tmp_path: Path) -> Path:
    """A folder with ``base.toml`` (the tiny scenario) and ``kb_mu.toml`` (2 x 4 grid)."""
    (tmp_path / "base.toml").write_text(base_text(), encoding="utf-8")
    (tmp_path / "kb_mu.toml").write_text(study_text(KB_MU), encoding="utf-8")
    return tmp_path
