"""How long this process has spent getting its numba kernels ready, and a clock that leaves it out.

numba compiles a kernel on its first call with new argument types (or loads it from its on-disk cache);
a compile takes seconds, a load milliseconds. Neither is planning: the planners time themselves with
`planning_clock`, the wall clock less every second numba spent compiling meanwhile, so a compile that
happens inside a plan (a kernel the warm-up did not reach) never counts as planning time. The
seconds themselves are reported apart: `take_kernel_seconds` gives the warm-ups' time (loads and
compiles) plus the compiles outside them since it was last called, which a plan's record reports as
`timing.compile_s`.

numba reports each compile as a "numba:compile" event (a cache load is not one); nested compiles (a
kernel's callees) are counted once, in the outermost.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from numba.core import event

_lock = threading.Lock()
_depth = 0  # nesting of the compile events under way
_started = 0.0  # perf_counter at the outermost compile's start
_compile_s = 0.0  # seconds of outermost compiles so far
_warm_s = 0.0  # seconds inside `warming` blocks so far
_compile_in_warm_s = 0.0  # of `_compile_s`, the seconds inside `warming` blocks
_warming = 0  # nesting of `warming` blocks
_taken_s = 0.0  # `kernel_seconds()` at the last `take_kernel_seconds`
_on_compile: list[Callable[[], None]] = []  # called once each, as the next compile starts


class _Listener(event.Listener):
    """Adds each outermost compile's duration to `_compile_s`."""

    def on_start(self, ev: event.Event) -> None:
        global _depth, _started
        with _lock:
            if _depth == 0:
                _started = time.perf_counter()
            _depth += 1
            calls = list(_on_compile)
            _on_compile.clear()
        for call in calls:
            call()

    def on_end(self, ev: event.Event) -> None:
        global _depth, _compile_s, _compile_in_warm_s
        with _lock:
            _depth -= 1
            if _depth == 0:
                seconds = time.perf_counter() - _started
                _compile_s += seconds
                if _warming:
                    _compile_in_warm_s += seconds


event.register("numba:compile", _Listener())


def when_compiling(call: Callable[[], None]) -> None:
    """Call `call()` once, when numba next starts compiling (not for a load from its cache): a command
    says so at the moment it has to wait."""
    with _lock:
        _on_compile.append(call)


def cancel_when_compiling(call: Callable[[], None]) -> None:
    """Forget a `when_compiling` call that has not happened."""
    with _lock:
        if call in _on_compile:
            _on_compile.remove(call)


def compile_seconds() -> float:
    """Seconds this process has spent compiling kernels so far (finished compiles)."""
    return _compile_s


def planning_clock() -> float:
    """A `time.perf_counter` that stops while numba compiles: differences of two readings are the time
    between them less the compiles that finished meanwhile [s]."""
    return time.perf_counter() - _compile_s


@contextmanager
def warming() -> Iterator[None]:
    """Count the block (a warm-up: kernels loaded or compiled) as kernel time."""
    global _warming, _warm_s
    t0 = time.perf_counter()
    _warming += 1
    try:
        yield
    finally:
        _warming -= 1
        _warm_s += time.perf_counter() - t0


def kernel_seconds() -> float:
    """Seconds this process has spent getting kernels ready: its warm-ups, and compiles outside them."""
    return _warm_s + _compile_s - _compile_in_warm_s


def take_kernel_seconds() -> float:
    """The kernel seconds since the previous call (since the process started, on the first): what a plan's
    record reports as its `compile_s`, so each second is reported once, by the first plan after it."""
    global _taken_s
    now = kernel_seconds()
    seconds, _taken_s = now - _taken_s, now
    return seconds
