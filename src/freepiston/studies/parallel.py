"""Where the chains of a sweep run: this process, local processes, or a Dask cluster.

Local processes stream each row back through a queue as soon as it is computed,
so the results file grows point by point. On Dask a whole chain is the unit
that comes back (``distributed`` is an optional dependency, imported only here).

Local workers die with the sweep: a worker asks the kernel to kill it when its
parent dies (``prctl(PR_SET_PDEATHSIG)`` on Linux), and a watchdog thread in every
worker ends it once its parent is gone (the portable fallback), so a sweep killed
with SIGKILL leaves no process behind computing for nobody.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import multiprocessing as mp
import os
import queue as queue_module
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor

from ..errors import FreepistonError
from .sweep import Chain, Done, SweepSpec, run_chain

_QUEUE = None  # the row queue of a worker process (set by the pool initializer)
PR_SET_PDEATHSIG = 1  # linux/prctl.h
WATCHDOG_PERIOD_S = 0.5  # how often a worker checks that its parent is alive


def default_workers() -> int:
    """The number of cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def run_chains(spec: SweepSpec, unit: str, chains: Sequence[Chain],
               handle: Callable[[Done], None], *, workers: int | None = None,
               scheduler: object | None = None) -> None:
    """Run every chain; ``handle`` each row in this process as it arrives."""
    if not chains:
        return
    if scheduler is not None:
        _run_dask(spec, unit, chains, handle, scheduler)
        return
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        from ..errors import EngineInputError

        raise EngineInputError("--workers", workers, "expected a whole number >= 1")
    if workers == 1 or len(chains) == 1:
        for chain in chains:
            run_chain(spec, unit, chain, handle)
        return
    _run_local(spec, unit, chains, handle, min(workers, len(chains)))


# --- local processes ----------------------------------------------------------------------
def _init_worker(q, parent: int) -> None:
    global _QUEUE
    _QUEUE = q
    tie_to_parent(parent)


def tie_to_parent(parent: int) -> None:
    """End this process when the process ``parent`` ends (module docstring)."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no libc: the watchdog only
            pass
    if os.getppid() != parent:  # the parent died before the tie was made
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True,
                     name="freepiston-parent-watchdog").start()


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(WATCHDOG_PERIOD_S)
    os._exit(1)  # orphaned: the sweep that wanted these rows is gone


def _worker_chain(spec: SweepSpec, unit: str, chain: Chain) -> int:
    return len(run_chain(spec, unit, chain, _QUEUE.put))


def _run_local(spec: SweepSpec, unit: str, chains: Sequence[Chain],
               handle: Callable[[Done], None], workers: int) -> None:
    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    rows = ctx.Queue()
    expected = sum(c.missing for c in chains)
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker,
                               initargs=(rows, os.getpid()))
    try:
        futures: list[Future] = [pool.submit(_worker_chain, spec, unit, c) for c in chains]
        received = 0
        while received < expected:
            try:
                item = rows.get(timeout=0.2)  # (row, state)
            except queue_module.Empty:
                _check_workers(futures, rows)
                continue
            received += 1
            handle(item)
        pool.shutdown(wait=True)
    except BaseException:
        _stop(pool)
        raise
    finally:
        rows.close()


def _check_workers(futures: Sequence[Future], rows) -> None:
    """Raise a worker's exception, or an error if every worker ended with rows missing."""
    for f in futures:
        if f.done() and f.exception() is not None:
            raise f.exception()
    if all(f.done() for f in futures) and rows.empty():
        raise FreepistonError("a sweep worker ended without returning its rows")


def _stop(pool: ProcessPoolExecutor) -> None:
    """Stop the pool now: cancel queued chains and end running workers."""
    processes = list(getattr(pool, "_processes", {}).values())  # no public API for this
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(timeout=5)


# --- Dask ------------------------------------------------------------------------------------
def _client(scheduler: object):
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - depends on the installation
        raise FreepistonError('--scheduler needs dask.distributed: '
                              'pip install "freepiston[distributed]"') from None
    if isinstance(scheduler, Client):
        return scheduler, False
    try:
        return Client(str(scheduler), timeout="10s"), True
    except (OSError, TimeoutError) as exc:
        raise FreepistonError(f"--scheduler {scheduler}: cannot connect ({exc})") from None


def _run_dask(spec: SweepSpec, unit: str, chains: Sequence[Chain],
              handle: Callable[[Done], None], scheduler: object) -> None:
    from distributed import as_completed

    client, owned = _client(scheduler)
    try:
        futures = [client.submit(run_chain, spec, unit, c, pure=False) for c in chains]
        try:
            for future in as_completed(futures):
                for item in future.result():
                    handle(item)
        except BaseException:
            client.cancel(futures)
            raise
    finally:
        if owned:
            client.close()
