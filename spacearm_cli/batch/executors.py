"""Where batch runs go: this process, a pool of worker processes, or a Dask distributed cluster.

Each executor is a context manager that runs a job function over jobs, yields the results in the order
they finish and, when left by an exception (Ctrl-C included), stops its workers. The job function and
the jobs must be picklable (module-level functions, plain data) for the pool and Dask.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import multiprocessing
import os
import re
import threading
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from types import TracebackType
from typing import Any, Protocol

from spacearm_cli.errors import BatchInputError, SpacearmError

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


# How long to wait for a Dask scheduler given with --address to answer [s]: a scheduler that is still
# starting is retried until then; anything else that listens there is refused after it.
DASK_CONNECT_TIMEOUT_S = 10.0


class RunLostError(SpacearmError):
    """A run the Dask cluster lost: the workers that ran it kept dying (`KilledWorker`, more often than
    `distributed.scheduler.allowed-failures` allows), or the client lost the scheduler. The batch ends
    with this one line (exit 2) instead of a traceback; the records that had arrived are kept."""


def _describe(job: Any) -> str:
    """A job in a message: its scenario file and seed when it has them (a batch `Job`), else its repr."""
    file, seed = getattr(job, "file", None), getattr(job, "seed", None)
    if file is not None and seed is not None:
        return f"{file}, seed {seed}"
    text = repr(job)
    return text if len(text) <= 80 else text[:77] + "..."


def _deaths(exc: Exception) -> str:
    """How many workers a `KilledWorker` says died running its task, and the last one (one line: Dask's
    own message is a paragraph)."""
    try:
        attempts = int(exc.args[2]) + 1
        last = getattr(exc.args[1], "address", exc.args[1])
    except (IndexError, TypeError, ValueError):
        return "the Dask workers that ran it died"
    workers = "1 Dask worker" if attempts == 1 else f"{attempts} Dask workers"
    return f"{workers} died running it, the last {last}"


def _reason(exc: BaseException) -> str:
    """Why a connection failed, without Dask's "in <object at 0x...>: " prefix."""
    text = re.sub(r"^in <[^>]*>: ", "", str(exc))
    if isinstance(exc, TimeoutError):
        return "timed out"
    return text or "the server closed the connection"


async def _dask_handshake(address: str, timeout: float) -> None:
    """Connect to `address` and exchange Dask's comm handshake, all within `timeout` seconds.

    A refused connection is retried until the deadline (the scheduler may be starting). The comm is
    aborted in any case, so that nothing is left for its finaliser to warn about."""
    from distributed.comm.addressing import parse_address
    from distributed.comm.registry import get_backend
    from distributed.security import Security

    deadline = time.monotonic() + timeout
    scheme, location = parse_address(address)
    connector = get_backend(scheme).get_connector()
    connection_args = Security().get_connection_args("client")  # as `Client` does: TLS from the config
    delay = 0.05
    while True:
        try:
            comm = await asyncio.wait_for(
                connector.connect(location, deserialize=True, **connection_args),
                timeout=max(0.01, deadline - time.monotonic()),
            )
            break
        except OSError as exc:  # TimeoutError included
            if time.monotonic() + delay >= deadline:
                raise OSError(f"no connection within {timeout:g} s ({_reason(exc)})") from None
            await asyncio.sleep(delay)
            delay = min(2 * delay, 1.0)
    try:
        await asyncio.wait_for(comm.write(comm.handshake_info()), max(0.01, deadline - time.monotonic()))
        answer = await asyncio.wait_for(comm.read(), max(0.01, deadline - time.monotonic()))
    except TimeoutError:
        raise TimeoutError(
            f"a server accepted the connection but did not answer as a Dask scheduler within {timeout:g} s"
        ) from None
    except Exception as exc:
        raise ValueError(
            f"the server there did not answer as a Dask scheduler ({type(exc).__name__}: {_reason(exc)})"
        ) from None
    finally:
        comm.abort()
    if not isinstance(answer, dict):
        raise ValueError("the server there did not answer as a Dask scheduler")


def check_dask_scheduler(address: str, timeout: float = DASK_CONNECT_TIMEOUT_S) -> None:
    """A `BatchInputError`, within about `timeout` seconds, unless a Dask server answers at `address`.

    Why: `Client(address, timeout=...)` bounds the TCP connect and the requests after it, but not Dask's
    comm handshake in between (dask/distributed#7698 took it out of the connect timeout), so a server that
    accepts and never answers (an HTTP server, a silent port) hangs the batch forever with no output. The
    handshake runs on its own event loop in a daemon thread, so it works whether or not the caller runs
    an event loop, and a stuck thread cannot keep the process alive."""
    failure: list[BaseException] = []

    def probe() -> None:
        try:
            asyncio.run(_dask_handshake(address, timeout))
        except Exception as exc:  # reported to the caller below
            failure.append(exc)

    thread = threading.Thread(target=probe, name="spacearm-dask-handshake", daemon=True)
    thread.start()
    thread.join(timeout + 5.0)
    if thread.is_alive():
        failure.append(TimeoutError(f"no Dask handshake within {timeout:g} s"))
    if failure:
        raise BatchInputError(f"cannot reach the Dask scheduler at {address}: {failure[0]}")


@contextlib.contextmanager
def _quiet(*names: str) -> Iterator[None]:
    """The loggers `names` silenced (below CRITICAL) while in the block."""
    loggers = [logging.getLogger(name) for name in names]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)


class DaskExecutor:
    """Runs on a Dask distributed cluster at `address`, or on a local cluster of `workers` processes on
    loopback when no address is given. The workers need spacearm installed (`pip install spacearm[dask]`).

    A worker that dies costs only the runs it held: the scheduler runs them again on another worker
    (`distributed.scheduler.allowed-failures` times at most), and each result is released once it has
    been fetched, so that the runs that had finished are not lost with the worker and run again."""

    def __init__(self, workers: int, address: str | None = None) -> None:
        self.workers = workers
        self.address = address
        self.description = (
            f"Dask cluster at {address}" if address else f"local Dask cluster, {workers} worker processes"
        )
        self._client: Any = None
        self._cluster: Any = None
        self._futures: dict[str, Any] = {}  # the runs submitted and not yet fetched, by key
        self._scheduler_lost = False

    def __enter__(self) -> DaskExecutor:
        self._scheduler_lost = False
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
                self._client = Client(self._cluster, set_as_default=False)
            else:
                check_dask_scheduler(self.address)
                self._client = Client(
                    self.address, timeout=f"{DASK_CONNECT_TIMEOUT_S:g}s", set_as_default=False
                )
        except (OSError, TimeoutError) as exc:
            self._close()
            where = self.address or "a local cluster"
            raise BatchInputError(f"cannot reach the Dask scheduler at {where}: {exc}") from None
        except BaseException:
            self._close()
            raise
        return self

    def _close(self) -> None:
        if self._client is not None:
            if self._scheduler_lost:
                # The client is still trying to reconnect; closing it cancels that, which Dask logs
                # with a traceback. The batch has said what happened in one line already.
                with _quiet("distributed.client", "distributed.utils"):
                    self._client.close()
            else:
                self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def __exit__(self, kind: type[BaseException] | None, *exc_info: object) -> None:
        if kind is not None and self._client is not None and self._futures:
            self._client.cancel(list(self._futures.values()))
        self._futures = {}
        self._close()

    def results(self, fn: JobFn, jobs: Sequence[Any]) -> Iterator[Any]:
        from concurrent.futures import CancelledError

        from dask.utils import funcname
        from distributed import KilledWorker
        from distributed import as_completed as dask_as_completed

        assert self._client is not None, "use the executor in a with statement"
        # A key names the job's place in the batch (run_job-7-<uuid>), so that the scheduler's log and
        # dashboard say which run they mean; Dask still groups the tasks as "run_job".
        name = funcname(fn)
        futures = [
            self._client.submit(fn, job, key=f"{name}-{index}-{uuid.uuid4()}", pure=False)
            for index, job in enumerate(jobs)
        ]
        job_of = {future.key: job for future, job in zip(futures, jobs, strict=True)}
        self._futures = {future.key: future for future in futures}  # what __exit__ cancels
        # The client's own event loop: as_completed would otherwise take the default client's, which
        # is another one's when the caller has a client of its own.
        pending = dask_as_completed(futures, loop=self._client.loop)
        del futures
        for future in pending:
            try:
                result = future.result()
            except KilledWorker as exc:
                raise RunLostError(
                    f"run {_describe(job_of[future.key])} was lost: {_deaths(exc)}; their logs may say "
                    "why (Dask gives up after distributed.scheduler.allowed-failures deaths)"
                ) from None
            except CancelledError as exc:  # not by us: __exit__ cancels only after the loop has ended
                reason = getattr(exc, "reason", None) or "no reason given"
                self._scheduler_lost = reason == "scheduler-connection-lost"
                if self._scheduler_lost:
                    where = f" at {self.address}" if self.address else ""
                    raise RunLostError(
                        f"lost the connection to the Dask scheduler{where} mid-batch: run "
                        f"{_describe(job_of[future.key])} and the others not yet finished were not recorded"
                    ) from None
                raise RunLostError(
                    f"run {_describe(job_of[future.key])} was cancelled by the Dask cluster ({reason})"
                ) from None
            # Let go of the result: the cluster forgets it, so a worker that dies later does not take
            # it along (the scheduler would run it again to keep it).
            del self._futures[future.key], job_of[future.key]
            future.release()
            del future
            yield result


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
        if address is not None:
            check_dask_scheduler(address)  # now, before the kernels load: a wrong address fails at once
        return DaskExecutor(workers, address)
    if address is not None:
        raise BatchInputError("--address is for --executor dask")
    return InlineExecutor(initializer) if workers == 1 else ProcessExecutor(workers, initializer)
