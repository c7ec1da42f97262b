"""numba's cache index under processes saving side by side (`spacearm_cli.core.jit`'s lock)."""

from __future__ import annotations

import multiprocessing
import os
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core import caching

from spacearm_cli.core import jit  # noqa: F401 - installs the locked save (a spawned child too)

PROCESSES = 6
KEYS_EACH = 15
STAMP = (1.0, 1)


def _save_many(folder: str, worker: int, locked: bool, start: multiprocessing.synchronize.Barrier) -> None:
    """Save `KEYS_EACH` entries of one function's cache, each key's data naming the key."""
    cache = caching.IndexDataCacheFile(folder, "kernel-1.py311", STAMP)
    save = caching.IndexDataCacheFile.save if locked else caching.IndexDataCacheFile._unlocked_save
    start.wait()
    for k in range(KEYS_EACH):
        key = (f"signature {worker}.{k}", "target")
        save(cache, key, {"key": key, "payload": bytes(2000 * (k + 1))})


def _race(folder: Path, locked: bool) -> tuple[int, int]:
    """Run the savers; return how many keys the index holds and how many of them load their own data."""
    folder.mkdir(parents=True, exist_ok=True)
    context = multiprocessing.get_context("spawn")
    start = context.Barrier(PROCESSES)
    workers = [
        context.Process(target=_save_many, args=(str(folder), w, locked, start)) for w in range(PROCESSES)
    ]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(60)
        assert worker.exitcode == 0
    cache = caching.IndexDataCacheFile(str(folder), "kernel-1.py311", STAMP)
    index = cache._load_index()
    own = sum(1 for key in index if (cache.load(key) or {}).get("key") == key)
    return len(index), own


@pytest.mark.skipif(not hasattr(caching.IndexDataCacheFile, "_unlocked_save"), reason="no fcntl here")
def test_side_by_side_saves_keep_every_signature_with_its_own_data(tmp_path: Path) -> None:
    held, own = _race(tmp_path, locked=True)
    assert (held, own) == (PROCESSES * KEYS_EACH, PROCESSES * KEYS_EACH)


@pytest.mark.skipif(not hasattr(caching.IndexDataCacheFile, "_unlocked_save"), reason="no fcntl here")
def test_the_race_is_real_without_the_lock(tmp_path: Path) -> None:
    """numba's own save loses or mixes up entries under the same load (what the lock is for); if this
    stops failing, numba has fixed it and the lock can go."""
    losses = [_race(tmp_path / str(trial), locked=False) for trial in range(3)]
    assert any(own < PROCESSES * KEYS_EACH for _, own in losses)


# A cached kernel calling a cached helper reached through a second module (the layout that made a
# moved module crash every later load: the kernel's own file is unchanged, so numba trusts its entry).
HELPER = (
    "from spacearm_cli.core.jit import njit\n\n\n@njit(cache=True)\ndef helper(x):\n"
    "    if x < 0.0:\n        raise ValueError('negative')\n    return x + 1.0\n"
)
KERNEL = (
    "from spacearm_cli.core.jit import njit\nfrom stalepkg.shared import helper\n\n\n"
    "@njit(cache=True)\ndef kernel(x):\n    return helper(x) * 2.0\n"
)
RUN = "from stalepkg.kernel import kernel\nprint(kernel(1.5))\n"


def _run_kernel(root: Path, cache: Path, strict: bool = False) -> subprocess.CompletedProcess[str]:
    """`stalepkg.kernel.kernel(1.5)` in a fresh process with the cache `cache` (`strict`: numba's own
    load, without the stale-entry fallback)."""
    prelude = (
        "from numba.core import caching\n"
        "import spacearm_cli.core.jit\n"
        "caching.Cache._load_overload = caching.Cache._strict_load_overload\n"
        if strict
        else ""
    )
    env = {**os.environ, "PYTHONPATH": f"{root}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    env["NUMBA_CACHE_DIR"] = str(cache)
    return subprocess.run(
        [sys.executable, "-c", prelude + RUN], capture_output=True, text=True, env=env, timeout=300
    )


def test_an_entry_naming_a_moved_module_is_compiled_again_not_a_crash(tmp_path: Path) -> None:
    package = tmp_path / "src" / "stalepkg"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "helpers.py").write_text(HELPER)
    (package / "shared.py").write_text("from stalepkg.helpers import helper  # noqa: F401\n")
    (package / "kernel.py").write_text(KERNEL)
    cache = tmp_path / "cache"
    first = _run_kernel(tmp_path / "src", cache)
    assert first.returncode == 0 and first.stdout.strip() == "5.0", first.stderr
    # The helper's module moves; the kernel's own file stays as it was, so its cached entry is stale.
    (package / "helpers.py").rename(package / "moved_helpers.py")
    (package / "shared.py").write_text("from stalepkg.moved_helpers import helper  # noqa: F401\n")
    strict = _run_kernel(tmp_path / "src", cache, strict=True)
    assert strict.returncode != 0 and "ModuleNotFoundError" in strict.stderr  # numba alone: the crash
    again = _run_kernel(tmp_path / "src", cache)
    assert again.returncode == 0 and again.stdout.strip() == "5.0", again.stderr
    assert _run_kernel(tmp_path / "src", cache).stdout.strip() == "5.0"  # and the new entry loads
