"""Shared fixtures: compile the kernels once so that no test pays (or reports) the compile time."""

from __future__ import annotations

import pytest

from spacearm_cli.core.warmup import warm_up


@pytest.fixture(scope="session", autouse=True)
def _compiled_kernels() -> None:
    warm_up()
