"""numba's cache index under processes saving side by side (`spacearm_cli.core.jit`'s lock)."""

from __future__ import annotations

import multiprocessing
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
