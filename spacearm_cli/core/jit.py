"""The decorators every kernel is compiled with, and numba's on-disk cache made safe for processes
that compile side by side.

numba saves a compiled signature by reading the function's cache index, taking the first data-file
number the index does not use, writing the index and then the data. Two processes saving different
signatures of one function at once can both take the same number: the index of one then points at the
other's machine code, and the next process to load it crashes. Importing this module replaces that save
with one that holds an advisory lock (`fcntl.flock`) on a file next to the index while it reads the
index, writes the data and only then the index, so a reader never finds an entry whose file is not yet
its own. Every kernel module imports `njit` (and `guvectorize`) from here, so the lock is in place
before anything compiles. Where `fcntl` is missing (Windows) numba's own save is kept.

numba also trusts a cached kernel as long as its own source file is unchanged, though the machine code
may name functions of other modules: when one of those has moved or been renamed, loading the entry
raises (a `ModuleNotFoundError` from its pickled environment). Such an entry is treated as absent here,
so the kernel is compiled again and the entry replaced, instead of the command failing.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from numba import guvectorize, njit
from numba.core import caching

__all__ = ["guvectorize", "njit"]

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]


@contextmanager
def _locked(index_path: str) -> Iterator[bool]:
    """Hold an exclusive advisory lock on `index_path`.lock while the block runs; yields False (and
    holds nothing) where the lock file cannot be opened, e.g. a read-only cache folder."""
    try:
        handle = open(index_path + ".lock", "ab")  # noqa: SIM115 - closed below
    except OSError:
        yield False
        return
    with handle:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
        try:
            yield True
        finally:
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)


def _locked_save(self: caching.IndexDataCacheFile, key: Any, data: Any) -> None:
    """numba's `IndexDataCacheFile.save` under the lock: the data file is written before the index
    names it, and the number is taken from the index as it is on disk under the lock."""
    with _locked(self._index_path) as held:
        if not held:
            _NUMBA_SAVE(self, key, data)
            return
        overloads = self._load_index()
        name = overloads.get(key)
        if name is None:
            taken = set(overloads.values())
            name = next(n for n in map(self._data_name, itertools.count(1)) if n not in taken)
        self._save_data(name, data)
        if overloads.get(key) != name:
            overloads[key] = name
            self._save_index(overloads)


def _load_or_miss(self: caching.Cache, sig: Any, target_context: Any) -> Any:
    """numba's `Cache._load_overload`, with an entry that cannot be rebuilt (a stale one) read as a
    cache miss (None), which makes numba compile the signature and save it over the entry."""
    try:
        return _NUMBA_LOAD(self, sig, target_context)
    except Exception:  # a stale entry: whatever it raises, compiling again gives the right kernel
        return None


if not hasattr(caching.Cache, "_strict_load_overload"):
    caching.Cache._strict_load_overload = caching.Cache._load_overload  # type: ignore[attr-defined]
_NUMBA_LOAD = caching.Cache._strict_load_overload  # type: ignore[attr-defined]
caching.Cache._load_overload = _load_or_miss  # type: ignore[method-assign]


# numba's own save, kept once on the class (a second import of this module must not wrap the wrapper).
if not hasattr(caching.IndexDataCacheFile, "_unlocked_save"):
    caching.IndexDataCacheFile._unlocked_save = caching.IndexDataCacheFile.save  # type: ignore[attr-defined]
_NUMBA_SAVE = caching.IndexDataCacheFile._unlocked_save  # type: ignore[attr-defined]
if fcntl is not None:
    caching.IndexDataCacheFile.save = _locked_save  # type: ignore[method-assign]
