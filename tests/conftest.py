"""Shared test settings: the hypothesis profile CI uses. Kernels compile lazily, on a test's first call."""

from __future__ import annotations

import os

from hypothesis import settings

# CI runs a fixed set of hypothesis examples (derandomize), so a submission's result does not depend on
# the draw; locally every run explores new examples (and keeps failures in .hypothesis/).
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
