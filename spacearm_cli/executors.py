"""Where batch runs go: this process, a pool of worker processes, or a Dask distributed cluster.

Each executor is a context manager that runs a job function over jobs, yields the results in the order
they finish and, when left by an exception (Ctrl-C included), stops its workers. The job function and
the jobs must be picklable (module-level functions, plain data) for the pool and Dask.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import re
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from types import TracebackType
from typing import Any, Protocol

from spacearm_cli.errors import BatchInputError

JobFn = Callable[[Any], Any]


class Executor(Protocol):
    """Runs a job function over jobs and yields the results in the order they finish."""

    description: str

    def __enter__(self) -> Executor: ...

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None: ...

    def results(self, fn: JobFn, jobs: Sequence[Any]) -> Iterator[Any]: ...


class InlineExecutor:
    """Every run in this process, one after the other (`--workers 1`: no start-up cost)."""

    description = "1 worker (this process)"

    def __init__(self, initializer: Callable[[], None] | None = None) -> None:
        self.initializer = initializer

    def __enter__(self) -> InlineExecutor:
        if self.initializer is not None:
            self.initializer()
        return self

    def __exit__(self, *exc_info: object) -> None:
        return None

    def results(self, fn: JobFn, jobs: Sequence[Any]) -> Iterator[Any]:
        for job in jobs:
            yield fn(job)


class ProcessExecutor:
    """A `ProcessPoolExecutor` of `workers` spawned processes (numba and fork do not mix well), each
    started with `initializer`."""

    def __init__(self, workers: int, initializer: Callable[[], None] | None = None) -> None:
        self.workers = workers
        self.initializer = initializer
        self.description = f"{workers} worker processes"
        self._pool: ProcessPoolExecutor | None = None
        self._futures: list[Future[Any]] = []

    def __enter__(self) -> ProcessExecutor:
        self._pool = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=self.initializer,
        )
        return self

    def __exit__(self, kind: type[BaseException] | None, *exc_info: object) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if kind is None:
            pool.shutdown(wait=True)
            return
        for future in self._futures:
            future.cancel()
        # Python < 3.14 has no terminate_workers(): end the running workers ourselves, so that an
        # interrupted batch does not wait for runs in flight.
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(timeout=5)

    def results(self, fn: JobFn, jobs: Sequence[Any]) -> Iterator[Any]:
        assert self._pool is not None, "use the executor in a with statement"
        self._futures = [self._pool.submit(fn, job) for job in jobs]
        for future in as_completed(self._futures):
            yield future.result()


class DaskExecutor:
    """Runs on a Dask distributed cluster at `address`, or on a local cluster of `workers` processes on
    loopback when no address is given. The workers need spacearm installed (`pip install spacearm[dask]`)."""

    def __init__(self, workers: int, address: str | None = None) -> None:
        self.workers = workers
        self.address = address
        self.description = (
            f"Dask cluster at {address}" if address else f"local Dask cluster, {workers} worker processes"
        )
        self._client: Any = None
        self._cluster: Any = None
        self._futures: list[Any] = []

    def __enter__(self) -> DaskExecutor:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise BatchInputError(
                "--executor dask needs Dask distributed: pip install 'spacearm[dask]'"
            ) from None
        try:
            if self.address is None:
                self._cluster = LocalCluster(
                    n_workers=self.workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    silence_logs=logging.ERROR,  # not the nanny's "still alive, killing" on Ctrl-C
                )
                self._client = Client(self._cluster)
            else:
                self._client = Client(self.address, timeout="10s")
        except (OSError, TimeoutError) as exc:
            self._close()
            where = self.address or "a local cluster"
            raise BatchInputError(f"cannot reach the Dask scheduler at {where}: {exc}") from None
        return self

    def _close(self) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def __exit__(self, kind: type[BaseException] | None, *exc_info: object) -> None:
        if kind is not None and self._client is not None and self._futures:
            self._client.cancel(self._futures)
        self._close()

    def results(self, fn: JobFn, jobs: Sequence[Any]) -> Iterator[Any]:
        from distributed import as_completed as dask_as_completed

        assert self._client is not None, "use the executor in a with statement"
        self._futures = [self._client.submit(fn, job, pure=False) for job in jobs]
        for future in dask_as_completed(self._futures):
            yield future.result()


def default_workers() -> int:
    """The CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


# A scheduler's address as Dask writes it: [protocol://]host:port (an IPv6 host in brackets).
DASK_ADDRESS = r"((tcp|tls|ucx|ws|wss)://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):\d{1,5}"


def make_executor(
    kind: str, workers: int, address: str | None = None, initializer: Callable[[], None] | None = None
) -> Executor:
    """`process` (one worker runs in this process) or `dask` (an existing cluster, or a local one); the
    local workers run `initializer` first."""
    if kind == "dask":
        if address is not None and not re.fullmatch(DASK_ADDRESS, address):
            raise BatchInputError(
                f"--address {address!r} is not a Dask scheduler address such as tcp://HOST:8786 or HOST:8786"
            )
        return DaskExecutor(workers, address)
    if address is not None:
        raise BatchInputError("--address is for --executor dask")
    return InlineExecutor(initializer) if workers == 1 else ProcessExecutor(workers, initializer)
