"""The runs of one call in chunks: in this process, or on the workers of a Dask cluster.

A chunk is a batch the model solves in lockstep (a list of cases, the samples of a Monte
Carlo chunk); :func:`ordered` gives each chunk's result in the order of the chunks, each as
soon as it and those before it are done, whatever ran it. Dask (``dask.distributed``, the
``dask`` extra) schedules the chunks, retries the chunk of a worker that died and moves the
data; this module only hands it the chunks and reads the results back in order. Nothing here
imports Dask until a client is asked for: a call without one runs as it always did.
"""

from __future__ import annotations

import contextlib
import gc
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator
from itertools import islice

INSTALL_HINT = "pip install 'runout[dask]'"
#: Seconds to wait for a scheduler before giving up on it.
CONNECT_TIMEOUT = 5.0
#: Chunks in flight (running, queued, or done and waiting for those before them) per worker thread.
IN_FLIGHT = 2
_END = object()  #: what follows the last chunk

#: Dask's configuration of the local workers (and what docs/cluster.md advises for a cluster's).
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}
#: How the local workers start: forked from this process on Linux, which has by then imported and
#: read what the runs need (two workers up in 0.27 s; a fresh interpreter importing Dask, numpy,
#: scipy and runout took 0.8 s); spawned elsewhere (fork is unsafe on macOS). A worker Dask starts
#: again after one died is spawned (the default), as this process is busy by then.
START_METHOD = "fork" if sys.platform.startswith("linux") else "spawn"
#: The environment Dask sets in a worker process before it starts, changed: glibc's own threshold
#: for trimming freed memory (Dask's 64 kB made the runs' many small arrays 1.5–1.8× slower).
SPAWN_ENVIRON = {"MALLOC_TRIM_THRESHOLD_": None}


class DaskUnavailable(ImportError):
    """Workers were asked for, and ``dask.distributed`` is not installed."""


class SchedulerUnreachable(ConnectionError):
    """No scheduler answered at the address given (or the address is none)."""


def require_dask():
    """The ``distributed`` module, or :class:`DaskUnavailable` saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise DaskUnavailable(f"running on workers needs Dask (dask.distributed): {INSTALL_HINT}") from None
    return distributed


def connect(address: str, timeout: float = CONNECT_TIMEOUT):
    """A :class:`distributed.Client` of the scheduler at ``address`` (``tcp://host:port``, or ``host:port``);
    :class:`SchedulerUnreachable`, naming the address, within about ``timeout`` [s] where none answers."""
    distributed = require_dask()
    from distributed.comm import parse_address
    from distributed.comm.registry import backends

    scheme, location = parse_address(address.strip()) if address.strip() else ("", "")
    if scheme not in backends or ":" not in location:
        raise SchedulerUnreachable(
            f"{address!r} is not a scheduler address: give SCHEME://HOST:PORT (tcp://10.0.0.5:8786) or HOST:PORT"
        )
    if scheme == "tcp":
        _refuse_if_refused(address.strip(), location, timeout)
    try:
        _refuse_if_silent(address.strip(), timeout)
        return distributed.Client(address.strip(), timeout=timeout)
    except SchedulerUnreachable:
        raise
    except (OSError, TimeoutError) as error:
        failure = SchedulerUnreachable(f"no Dask scheduler answered at {address} within {timeout:g} s ({error})")
    except Exception as error:  # something else answered (a web server: the dashboard's port, 8787)
        failure = SchedulerUnreachable(
            f"what answered at {address} is not a Dask scheduler ({type(error).__name__}); a scheduler's address"
            " is its tcp:// one (port 8786 by default), not its dashboard's"
        )
    # the client that failed to start closes itself when it is collected: now, once its error is gone,
    # not inside the next client's or cluster's start, which holds the lock its close waits for (the
    # process hung there for good)
    gc.collect()
    raise failure


def _refuse_if_refused(address: str, location: str, timeout: float) -> None:
    """:class:`SchedulerUnreachable` at once if nothing listens at ``location`` (``host:port``): Dask's
    client tries again and again until its timeout, even when every try is refused."""
    import socket

    from distributed.comm import parse_host_port

    try:
        socket.create_connection(parse_host_port(location), timeout=timeout).close()
    except ConnectionRefusedError:
        raise SchedulerUnreachable(f"no Dask scheduler answered at {address}: the connection was refused") from None
    except OSError:  # an unknown host, a timeout: the client says so, in its own time
        pass


def _refuse_if_silent(address: str, timeout: float) -> None:
    """:class:`SchedulerUnreachable` if what accepts a connection at ``address`` does not answer Dask's
    handshake within ``timeout``: Dask's client waits for that answer without end (a listener that
    says nothing held it for minutes). A scheduler answers in milliseconds; what else goes wrong
    (nothing there, a web server's answer) is raised as Dask's connection raises it, unless the
    deadline comes first (an unknown host's retries end with it): either way no scheduler answered."""
    import asyncio

    from distributed.comm import connect as open_comm

    async def handshake():
        comm = await asyncio.wait_for(open_comm(address, timeout=timeout), timeout)
        await comm.close()

    try:
        asyncio.run(handshake())
    except asyncio.TimeoutError:
        raise SchedulerUnreachable(f"no Dask scheduler answered at {address} within {timeout:g} s") from None


@contextlib.contextmanager
def local_client(workers: int):
    """A client of a :class:`distributed.LocalCluster` of ``workers`` processes of one thread each,
    closed (its processes ended) when the block ends, however it ends.

    The workers start as :data:`START_METHOD` says, so call this before other threads of the
    process start (a progress bar's). Their statistical profiler is off (:data:`WORKER_CONFIG`):
    sampling the stack of a run every 10 ms took a third more time than the run; and spawned
    workers trim freed memory as glibc does (:data:`SPAWN_ENVIRON`). The scheduler serves no web pages
    (its health and metrics pages, on a free port: on Dask's 8787, taken by another cluster, it
    warned on stderr that the port was taken), and Dask logs nothing short of
    critical: a run's failure is its own error line, and a worker's heartbeat cut off by Ctrl-C
    printed a traceback.
    """
    distributed = require_dask()
    import logging

    import dask

    environ = {**dask.config.get("distributed.nanny.pre-spawn-environ"), **SPAWN_ENVIRON}
    start = {"distributed.worker.multiprocessing-method": START_METHOD, "distributed.nanny.pre-spawn-environ": environ}
    with dask.config.set({**WORKER_CONFIG, **start}), _interrupts_ignored():
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
            scheduler_kwargs={"dashboard_address": ":0"}, silence_logs=logging.CRITICAL,
        )  # fmt: skip
    try:
        with distributed.Client(cluster) as client:
            client.run(_one_thread_per_pool)
            yield client
    finally:
        cluster.close()


@contextlib.contextmanager
def _interrupts_ignored():
    """SIGINT ignored while the block runs (in the main thread; in another, as it is): the workers
    started in it inherit that, so that Ctrl-C, which the terminal sends to them too, is this
    process's to act on (it ends them) instead of each one's (a traceback each, and a slow end)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _one_thread_per_pool() -> None:
    """The native thread pools of this process (OpenBLAS) limited to one thread: what Dask's
    environment gives a spawned worker. A forked one has this process's pool (a thread a core),
    and two such workers on two cores made the exact method's table products 1.5–2× slower."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)


def slots(client) -> int:
    """The chunks ``client`` runs at once (its workers' threads); 1 in this process (no client)."""
    return 1 if client is None else max(1, sum(client.nthreads().values()))


def chunked(items: Iterable, workers: int, most: int) -> Iterator[list]:
    """``items`` as lists of ``most`` at most, made smaller where there are fewer than ``most`` a
    worker, so that each of ``workers`` gets a share (about the same: the last may be shorter)."""
    items = iter(items)
    head = list(islice(items, most * workers))
    size = most if len(head) == most * workers else max(1, -(-len(head) // workers))
    yield from (head[start : start + size] for start in range(0, len(head), size))
    while block := list(islice(items, most)):
        yield block


def ordered(function: Callable, chunks: Iterable, client=None, progress=None) -> Iterator:
    """``function(chunk)`` of each chunk, in the order of ``chunks``, each as soon as it and the
    ones before it are done; with ``client`` (a :class:`distributed.Client`), on its workers.

    ``function`` must pickle (a module's function, or a :func:`functools.partial` of one);
    ``progress(len(chunk))``, if given, is called as each chunk is done, in whatever order.
    A chunk's exception is raised in its place, after the results of the chunks before it;
    the chunks not yet done are then cancelled, as they are when the caller stops early.
    """
    if client is None:
        for chunk in chunks:
            result = function(chunk)
            if progress is not None:
                progress(len(chunk))
            yield result
        return
    yield from _on_workers(function, iter(chunks), client, progress)


def _on_workers(function: Callable, chunks: Iterator, client, progress) -> Iterator:
    from distributed import as_completed

    limit = IN_FLIGHT * slots(client)
    running, done, completed = {}, {}, as_completed()  # future → (number, size); number → future
    submitted = returned = 0
    sent_all = False
    try:
        while True:
            while not sent_all and len(running) + len(done) < limit:
                chunk = next(chunks, _END)
                sent_all = chunk is _END
                if not sent_all:
                    future = client.submit(function, chunk, pure=False)
                    running[future], submitted = (submitted, len(chunk)), submitted + 1
                    completed.add(future)
            while returned in done:
                yield done.pop(returned).result()  # the chunk's exception, if it raised one
                returned += 1
            if not running:  # every chunk sent has been given back
                if sent_all:
                    return
                continue
            future = next(completed)
            number, size = running.pop(future)
            done[number] = future
            if progress is not None:
                progress(size)
    finally:  # a closed client (the caller gone first: a broken pipe) has no chunks left to cancel
        if (running or done) and client.status == "running":
            client.cancel(list(running) + list(done.values()))
