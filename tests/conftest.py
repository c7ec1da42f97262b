"""Shared fixtures: compile the kernels once so that no test pays (or reports) the compile time."""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

from spacearm_cli.core.warmup import warm_up

# CI runs a fixed set of hypothesis examples (derandomize), so a submission's result does not depend on
# the draw; locally every run explores new examples (and keeps failures in .hypothesis/).
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture(scope="session", autouse=True)
def _compiled_kernels() -> None:
    warm_up()
