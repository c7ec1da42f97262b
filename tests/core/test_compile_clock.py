"""The compile clock: numba's compiles are counted, and left out of the planning clock."""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from spacearm_cli.core import compile_clock


def _fresh_kernel() -> object:
    """A kernel never compiled before (no cache): its first call compiles."""

    @njit(cache=False)
    def kernel(x: np.ndarray) -> float:
        total = 0.0
        for k in range(x.shape[0]):
            total += np.sin(x[k]) * np.cos(x[k])
        return total

    return kernel


def test_a_compile_is_counted_and_left_out_of_the_planning_clock() -> None:
    kernel = _fresh_kernel()
    wall0, clock0, compiled0 = (
        time.perf_counter(),
        compile_clock.planning_clock(),
        compile_clock.compile_seconds(),
    )
    kernel(np.ones(3))  # type: ignore[operator]
    wall = time.perf_counter() - wall0
    clock = compile_clock.planning_clock() - clock0
    compiled = compile_clock.compile_seconds() - compiled0
    assert compiled > 0.02  # a numba compile takes tens of milliseconds at least
    assert compiled <= wall
    assert clock < wall - 0.9 * compiled  # the compile is not on the planning clock
    compiled0 = compile_clock.compile_seconds()
    kernel(np.ones(3))  # type: ignore[operator]
    assert compile_clock.compile_seconds() == compiled0  # compiled once


def test_when_compiling_calls_once_at_the_next_compile_and_can_be_cancelled() -> None:
    calls: list[str] = []
    compile_clock.when_compiling(lambda: calls.append("compiling"))
    assert calls == []
    _fresh_kernel()(np.ones(2))  # type: ignore[operator]
    assert calls == ["compiling"]
    _fresh_kernel()(np.ones(2))  # type: ignore[operator]
    assert calls == ["compiling"]

    def never() -> None:
        calls.append("cancelled")

    compile_clock.when_compiling(never)
    compile_clock.cancel_when_compiling(never)
    _fresh_kernel()(np.ones(2))  # type: ignore[operator]
    assert calls == ["compiling"]


def test_kernel_seconds_are_reported_once_and_include_warm_ups() -> None:
    compile_clock.take_kernel_seconds()
    assert compile_clock.take_kernel_seconds() < 1e-3  # nothing since
    with compile_clock.warming():
        time.sleep(0.05)  # a warm-up that loads from the cache: no compile event, still kernel time
        _fresh_kernel()(np.ones(2))  # type: ignore[operator]
    taken = compile_clock.take_kernel_seconds()
    assert taken >= 0.05
    before = compile_clock.compile_seconds()
    _fresh_kernel()(np.ones(2))  # type: ignore[operator]  # outside a warm-up: counted too
    compiled = compile_clock.compile_seconds() - before
    assert abs(compile_clock.take_kernel_seconds() - compiled) < 1e-9
