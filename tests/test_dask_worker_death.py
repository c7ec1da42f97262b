"""The Dask executor when the cluster misbehaves: a worker killed mid-batch costs only the runs it held
(records as in a local run), a run that keeps killing its workers ends the batch with one clear error,
and an --address where no Dask scheduler answers fails in bounded time with one line, never a hang."""

from __future__ import annotations

import http.server
import logging
import os
import signal
import socket
import socketserver
import subprocess
import sys
import threading
import time
from collections import Counter
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import Any

import dask
import pytest
from distributed import Client, LocalCluster
from distributed.diagnostics.plugin import SchedulerPlugin

from spacearm_cli import batch
from spacearm_cli.batch.executors import DaskExecutor, InlineExecutor, RunLostError, check_dask_scheduler
from spacearm_cli.errors import BatchInputError

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"
SEEDS = 16  # about 0.15 s a run: with 2 workers the batch outlasts the kill by a few seconds
KILL_AFTER = 4  # records fetched before one worker is killed


def _cluster(n_workers: int) -> LocalCluster:
    """A cluster of `n_workers` single-thread worker processes on loopback, without a dashboard."""
    return LocalCluster(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )


class TransitionLog(SchedulerPlugin):
    """Which worker each task was given to, and on which it finished, in order (scheduler side, so that a
    dead worker's part is not lost with it)."""

    def __init__(self, scheduler: Any) -> None:
        self.scheduler = scheduler
        self.assigned: list[tuple[str, str]] = []  # (key, worker address), each time it is sent to run
        self.finished: list[tuple[str, str]] = []  # (key, worker address), each time it is in memory

    def transition(self, key: Any, start: str, finish: str, *args: Any, **kwargs: Any) -> None:
        if finish == "processing":
            worker = self.scheduler.tasks[key].processing_on
            self.assigned.append((str(key), worker.address if worker is not None else "?"))
        elif finish == "memory":
            self.finished.append((str(key), str(kwargs.get("worker", "?"))))


def _index(key: str) -> int:
    """The job's place in the batch, from the executor's key `run_job-<index>-<uuid>`."""
    return int(key.split("-")[1])


@pytest.mark.slow
def test_a_worker_killed_mid_batch_costs_only_the_runs_it_held(tmp_path: Path) -> None:
    """SIGKILL one of two workers after KILL_AFTER records: the scheduler runs what it held elsewhere, the
    records equal a local run's, and no run whose record had arrived runs again."""
    entries = batch.prepare([CASE2], SEEDS)
    jobs = batch.jobs_of(entries)
    fetched: list[int] = []  # job indices, in the order their records arrived
    index_of = {(job.file, job.seed): i for i, job in enumerate(jobs)}
    kill: dict[str, Any] = {}
    t0 = time.perf_counter()
    # The test's own client is the current one while the executor runs: the executor must keep to its
    # own client (its as_completed once followed the current client's event loop, and failed).
    with _cluster(2) as cluster, Client(cluster) as client:
        log = TransitionLog(cluster.scheduler)
        cluster.scheduler.add_plugin(log)
        pids: dict[str, int] = client.run(os.getpid)
        assert len(pids) == 2

        def kill_a_busy_worker(record: batch.BatchRecord) -> None:
            """After KILL_AFTER records, SIGKILL the worker process that holds the most runs."""
            fetched.append(index_of[record.file, record.run.seed])
            if len(fetched) == KILL_AFTER:
                processing = client.processing()
                victim = max(pids, key=lambda address: len(processing.get(address, ())))
                kill.update(address=victim, held=set(processing.get(victim, ())), fetched=len(fetched))
                os.kill(pids[victim], signal.SIGKILL)

        executor = DaskExecutor(2, cluster.scheduler_address)
        outcome = batch.execute(entries, jobs, executor, tmp_path / "dask", kill_a_busy_worker)
    dask_s = time.perf_counter() - t0
    reference = batch.execute(entries, jobs, InlineExecutor(batch.warm_worker), tmp_path / "inline")
    print(f"dask batch with a killed worker: {dask_s:.1f} s; inline: {reference.wall_s:.1f} s")

    # The kill happened while the batch ran, to a worker that held runs.
    assert kill and kill["fetched"] == KILL_AFTER < len(fetched) == SEEDS
    assert kill["held"], "the killed worker held no run"
    # Every run once, as in a local run, none an error.
    assert not outcome.interrupted and outcome.total == SEEDS
    assert sorted(r.run.seed for r in outcome.records) == sorted(j.seed for j in jobs)
    assert [batch.strip_timing(r) for r in outcome.records] == [
        batch.strip_timing(r) for r in reference.records
    ]
    assert all(r.run.status != "error" and r.run.error is None for r in outcome.records)
    # The runs given to the dead worker, and only those, were run again, on another worker.
    workers: dict[str, list[str]] = {}  # key: the workers it was given to, in order
    for key, worker in log.assigned:
        workers.setdefault(key, []).append(worker)
    again = {key for key, given in workers.items() if len(given) > 1}
    assert again, "no run was given to another worker after the kill"
    assert all(workers[key][0] == kill["address"] not in workers[key][1:] for key in again)
    # A run whose record had arrived before the kill never ran again: its result was let go, so the
    # dead worker did not take it along.
    before = set(fetched[:KILL_AFTER])
    assert not any(_index(key) in before for key in again)
    finished = Counter(key for key, _ in log.finished)
    assert all(n == 1 for key, n in finished.items() if _index(key) in before)
    assert len(again) <= len(kill["held"]) + 2  # what it ran or queued, and a result not yet fetched


@pytest.mark.slow
def test_a_run_that_kills_every_worker_it_gets_is_one_clear_error() -> None:
    """Dask's `KilledWorker` (the retries used up) becomes a `RunLostError`: one line naming the run."""
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),  # the first death gives up
        _cluster(1) as cluster,
        DaskExecutor(1, cluster.scheduler_address) as executor,
        pytest.raises(
            RunLostError,
            match=r"^run 3 was lost: 1 Dask worker died running it, the last tcp://127\.0\.0\.1:\d+; ",
        ),
    ):
        list(executor.results(os._exit, [3]))  # the worker process exits at once


# ---------------------------------------------------------------------------------------------
# --address where no Dask scheduler answers.


@contextmanager
def _server(kind: str) -> Iterator[int]:
    """A loopback port where `kind` listens: "silent" accepts and never answers, "closing" accepts and
    closes, "http" is http.server; "closed" is a port nobody listens on. Yields the port."""
    if kind == "closed":
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            port = probe.getsockname()[1]
        yield port
        return
    held: list[socket.socket] = []  # a silent server's connections, open until the test ends
    if kind == "http":

        class Quiet(http.server.SimpleHTTPRequestHandler):
            def log_message(self, format: str, *args: Any) -> None:
                """No request log on the test's stderr."""

        server: socketserver.TCPServer = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    else:

        class Handler(socketserver.BaseRequestHandler):
            def handle(self) -> None:
                """Keep the connection open and say nothing, or close it at once."""
                if kind == "silent":
                    held.append(self.request)

        class Server(socketserver.ThreadingTCPServer):
            daemon_threads = True

            def shutdown_request(self, request: Any) -> None:
                """Close the connection, unless it is a silent server's."""
                if kind != "silent":
                    super().shutdown_request(request)

        server = Server(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield server.server_address[1]
    finally:
        server.shutdown()
        server.server_close()
        for connection in held:
            connection.close()


KINDS = ("silent", "closing", "http", "closed")


@pytest.mark.parametrize("kind", KINDS)
def test_a_port_where_no_dask_scheduler_answers_is_refused_within_the_timeout(kind: str) -> None:
    """The handshake check is bounded by its timeout whatever listens (Dask's own handshake is not)."""
    with _server(kind) as port:
        t0 = time.perf_counter()
        with pytest.raises(
            BatchInputError, match=f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}"
        ):
            check_dask_scheduler(f"tcp://127.0.0.1:{port}", timeout=1.0)
        assert time.perf_counter() - t0 < 3.0


def test_a_dask_scheduler_passes_the_check() -> None:
    """A real scheduler answers the handshake, and the check leaves it be."""
    with _cluster(0) as cluster:
        check_dask_scheduler(cluster.scheduler_address, timeout=5.0)


def _spacearm(argv: list[str], timeout: float) -> tuple[int, str, float]:
    """Run `python -m spacearm_cli ARGV`: its exit code, its stderr, and how long it took [s] (killed,
    and a test failure, after `timeout`)."""
    t0 = time.perf_counter()
    try:
        done = subprocess.run(
            [sys.executable, "-m", "spacearm_cli", *argv],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"spacearm {' '.join(argv)}: still running after {timeout:g} s")
    return done.returncode, done.stderr, time.perf_counter() - t0


@pytest.mark.slow
def test_batch_with_an_address_where_no_dask_scheduler_answers_is_one_line_and_exit_2(tmp_path: Path) -> None:
    """Each kind of port in its own process, all at once (three wait out the 10 s connect timeout):
    exit 2, one line, no traceback, long before the 240 s a silent server used to hang the batch. The
    time includes the command's start-up (Python, kernels), slow when the four share a busy machine."""
    with ExitStack() as stack, ThreadPoolExecutor(len(KINDS)) as pool:
        ports = {kind: stack.enter_context(_server(kind)) for kind in KINDS}
        runs = {
            kind: pool.submit(
                _spacearm,
                [
                    *("batch", str(CASE2), "--seeds", "1", "--executor", "dask"),
                    *("--address", f"tcp://127.0.0.1:{port}", "--out", str(tmp_path / kind)),
                ],
                90,
            )
            for kind, port in ports.items()
        }
        for kind, run in runs.items():
            code, stderr, seconds = run.result()
            lines = [line for line in stderr.splitlines() if line.strip() and "compiled kernels" not in line]
            print(f"{kind}: {seconds:.1f} s: {lines}")
            assert code == 2, f"{kind}: exit {code}: {stderr}"
            assert len(lines) == 1 and "Traceback" not in stderr, f"{kind}: {stderr}"
            assert f"cannot reach the Dask scheduler at tcp://127.0.0.1:{ports[kind]}" in lines[0], stderr
            assert seconds < 60, f"{kind}: {seconds:.1f} s"  # (30.2 s seen with four processes at load 4.6)
