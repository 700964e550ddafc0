"""The executor seam: where the workbench's independent units of work run.

Serial by default (``distributed`` not imported, nothing started; pint may import dask's
core on its own).  With a scheduler the same units run
on ``dask.distributed``: ``"local"`` starts a LocalCluster on this machine (processes, one
thread each, as many workers as cores unless ``RAILWB_WORKERS`` says otherwise);
``"tcp://HOST:PORT"`` connects to a cluster a user already has (a ``dask scheduler``, a
dask-jobqueue cluster).  The scheduler is chosen by the ``scheduler`` argument, else the
environment variable ``RAILWB_SCHEDULER``, else serial; the command line's
``--scheduler`` and a study's ``study.scheduler`` pass it down.  Nothing else in the code
knows which one runs: an analysis calls :func:`pmap` with a module-level function and plain
arguments (arrays, frozen parameter objects, mappings) and gets the results in order.

What is sent: python-control ``StateSpace`` objects and solved cvxpy problems do not pickle
reliably (python-control #1162, cvxpy #1438), so a task receives plain arrays and frozen
parameter objects and builds any python-control or cvxpy object itself.  Results do not
depend on the number of workers: the work is split the same way serially (fixed blocks,
seeds or random draws made before the split).  Each worker keeps BLAS at one thread (the
nanny's ``OMP_NUM_THREADS``/``MKL_NUM_THREADS``/``OPENBLAS_NUM_THREADS`` = 1, checked by
:func:`worker_threads`).  A task whose worker dies is retried on another one
(:data:`RETRIES`); Ctrl-C cancels the outstanding futures.
"""
from __future__ import annotations

import contextlib
import os
import threading

from plants import ModelError
from workbench.progress import Progress

__all__ = ["Executor", "executor", "pmap", "scheduler_from", "local_workers", "RETRIES", "CONNECT_TIMEOUT_S"]

#: Times a task is retried when its worker dies.
RETRIES = 3
#: The size of one map's arguments above which dask warns (see :meth:`Executor.map`).
LARGE_GRAPH = "500 MiB"
#: Seconds to reach a scheduler before giving up with one line naming the address.
CONNECT_TIMEOUT_S = 10.0

_state = threading.local()


def scheduler_from(value=None):
    """The scheduler to use: ``value`` (None, ``"serial"``, ``"local"`` or a
    ``tcp://HOST:PORT`` address), else ``RAILWB_SCHEDULER``, else None (serial).

    Parameters
    ----------
    value : str, optional

    Returns
    -------
    str or None
        ``"local"``, an address, or None for serial.
    """
    env = value is None
    v = value if value is not None else os.environ.get("RAILWB_SCHEDULER")
    if v is None or v == "" or v == "serial":
        return None
    what = "RAILWB_SCHEDULER" if env else "scheduler"
    if not isinstance(v, str) or not (v == "local" or _address_ok(v)):
        raise ModelError(f"{what} = {v!r}: expected 'serial', 'local' or an address 'tcp://HOST:PORT' "
                         "(port 1…65535)")
    return v


def _address_ok(v) -> bool:
    """``tcp://HOST:PORT`` or ``tls://HOST:PORT`` with a host and a port 1…65535."""
    import re
    m = re.fullmatch(r"(tcp|tls)://(\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+):([0-9]{1,5})/?", v)
    return bool(m) and 1 <= int(m.group(3)) <= 65535


class Executor:
    """Runs a function over items, in order (serial, or on a ``dask.distributed.Client``).

    Parameters
    ----------
    client : distributed.Client, optional
        None for serial.
    """

    def __init__(self, client=None):
        self.client = client

    @property
    def distributed(self) -> bool:
        """Whether the work goes to dask workers.

        Returns
        -------
        bool
        """
        return self.client is not None

    def map(self, fn, items, *, label: str = "", progress=None, pure: bool = True, stop=None) -> list:
        """``[fn(item) for item in items]``, each item a task when distributed.

        Parameters
        ----------
        fn : callable
            A module-level function (it is pickled by reference).
        items : iterable
            Its arguments, one per task (plain data).
        label : str
            The progress bar's label.
        progress : bool, optional
            Show the bar (None: only on a terminal); it counts finished tasks.
        pure : bool
            Passed to dask: identical tasks may share one result.
        stop : callable, optional
            ``stop(result)`` true for a result after which the rest is not needed (a study
            error): serially the work stops there and the list ends with it; distributed, every
            task runs and the caller takes the first such result in order — the same one.

        Returns
        -------
        list
            The results in the order of ``items`` (serially, up to the first ``stop``).
        """
        items = list(items)
        with Progress(len(items), label, enabled=progress) as bar:
            if self.client is None:
                out = []
                for it in items:
                    out.append(fn(it))
                    bar.update()
                    if stop is not None and stop(out[-1]):
                        break
                return out
            import dask
            from distributed import as_completed
            # a report's design tasks carry their time-domain runs' histories (about 0.5 MB a
            # run, 77 MB for the design study's 144): above dask's 10 MB "large graph" warning,
            # measured cheap on one machine, and said in the guide instead of on every run
            with dask.config.set({"distributed.admin.large-graph-warning-threshold": LARGE_GRAPH}):
                futures = self.client.map(fn, items, retries=RETRIES, pure=pure)
            index = {f.key: i for i, f in enumerate(futures)}
            out = [None] * len(items)
            try:
                for fut in as_completed(futures):
                    out[index[fut.key]] = fut.result()
                    bar.update()
            except BaseException:
                self.client.cancel(futures)
                raise
            return out


#: The environment the nanny gives each local worker: BLAS on one thread (dask's default), and
#: glibc's trim threshold left at its default — dask's MALLOC_TRIM_THRESHOLD_ = 64 KiB returns
#: memory to the system after every large free and made these numpy-heavy tasks 40 % slower
#: (measured: one report design 4.1 s in this process, 5.6 s with the variable, 6.2 s in a worker).
WORKER_ENV = {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1}
#: Dask settings of the local workers: no statistical profiler (a thread that takes the GIL
#: every 10 ms to walk the task's stack) and no GIL-contention monitor — the workbench's
#: tasks are long pure-Python/numpy calls, and these made them about 15 % slower on two
#: busy workers (measured: the default study's 14 report designs, 31.8 s of task time on
#: two dask workers against 27.6 s in a plain process pool).
WORKER_CONFIG = {"distributed.worker.profile.enabled": False, "distributed.admin.system-monitor.gil.enabled": False}


#: The most local workers ``RAILWB_WORKERS`` may ask for (each is a process of its own).
MAX_LOCAL_WORKERS = 256


def local_workers() -> int:
    """The number of LocalCluster workers: ``RAILWB_WORKERS`` (a whole number 1…
    :data:`MAX_LOCAL_WORKERS`), else the number of cores.

    Returns
    -------
    int

    Raises
    ------
    ModelError
        If ``RAILWB_WORKERS`` is not such a number (one line naming the variable).
    """
    v = os.environ.get("RAILWB_WORKERS", "").strip()
    if not v:
        return os.cpu_count() or 1
    try:
        n = int(v)
    except ValueError:
        n = 0
    if not 1 <= n <= MAX_LOCAL_WORKERS:
        raise ModelError(f"RAILWB_WORKERS = {v!r}: expected a whole number of local workers 1…{MAX_LOCAL_WORKERS} "
                         "(unset: one per core)")
    return n


def dask_setup(worker):
    """The local workers' preload (``distributed.worker.preload``): a worker ignores SIGINT.
    A terminal's Ctrl-C goes to the whole process group; the workbench's process handles
    it (cancels the futures, closes the cluster, says one line) and the workers, which it
    closes, do not print tracebacks of their own."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _local_cluster():
    import dask
    from distributed import Client, LocalCluster
    n = local_workers()
    cfg = {"distributed.nanny.pre-spawn-environ": dict(WORKER_ENV), "distributed.worker.preload": [__name__],
           **WORKER_CONFIG}
    with dask.config.set(cfg):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=50)
    return Client(cluster), cluster


def _remote_client(address):
    """A Client of ``address`` within :data:`CONNECT_TIMEOUT_S` (a hard limit: a service
    that accepts the connection but is not a dask scheduler — a dashboard's port — would
    otherwise hold the handshake for ever); anything that goes wrong is one line naming the
    address."""
    from distributed import Client
    box = {}

    def connect():
        try:
            box["client"] = Client(address, timeout=CONNECT_TIMEOUT_S)
        except BaseException as exc:          # (a garbage reply can be a MemoryError: say what it was)
            box["error"] = exc
    t = threading.Thread(target=connect, name="railwb-connect", daemon=True)
    t.start()
    t.join(CONNECT_TIMEOUT_S + 2.0)
    if t.is_alive():
        raise ModelError(f"scheduler {address}: no dask scheduler answered within {CONNECT_TIMEOUT_S:g} s (something "
                         "accepts connections there: is it the scheduler's address, not its dashboard's?); start one "
                         "(dask scheduler) or use --scheduler local")
    exc = box.get("error")
    if isinstance(exc, (OSError, TimeoutError)):
        raise ModelError(f"scheduler {address}: not reachable within {CONNECT_TIMEOUT_S:g} s "
                         f"({type(exc).__name__}); start it (dask scheduler) or use --scheduler local") from None
    if isinstance(exc, (KeyboardInterrupt, SystemExit)):
        raise exc
    if exc is not None:
        raise ModelError(f"scheduler {address}: did not answer as a dask scheduler ({type(exc).__name__}); "
                         "start one (dask scheduler) or use --scheduler local") from None
    client = box["client"]
    if not client.scheduler_info().get("workers"):
        import warnings
        warnings.warn(f"scheduler {address} has no workers yet: the tasks wait until one joins "
                      "(start them with dask worker ADDRESS)", RuntimeWarning, stacklevel=4)
    return client


def _connect(scheduler):
    if scheduler == "local":
        return _local_cluster()
    return _remote_client(scheduler), None


@contextlib.contextmanager
def executor(scheduler=None):
    """The executor for a block of work: serial, or a dask client for the block's duration
    (a LocalCluster is started and closed with it; an address is connected to and left
    running).  Nested calls reuse the outer executor.

    Parameters
    ----------
    scheduler : str or distributed.Client, optional
        See :func:`scheduler_from`; a Client of the caller's is used as it is (not closed).

    Yields
    ------
    Executor
    """
    outer = getattr(_state, "executor", None)
    if outer is not None:
        yield outer
        return
    client = cluster = None
    if hasattr(scheduler, "submit") and hasattr(scheduler, "map"):      # a distributed.Client of the caller's
        ex = Executor(scheduler)
    else:
        sched = scheduler_from(scheduler)
        if sched is not None:
            client, cluster = _connect(sched)
        ex = Executor(client)
    _state.executor = ex
    try:
        yield ex
    finally:
        _state.executor = None
        if client is not None:                         # ours: close it (a caller's Client is left open)
            client.close()
        if cluster is not None:
            cluster.close()


def current() -> Executor:
    """The executor of the enclosing :func:`executor` block, or a serial one.

    Returns
    -------
    Executor
    """
    return getattr(_state, "executor", None) or Executor()


def pmap(fn, items, *, label: str = "", progress=None, stop=None) -> list:
    """``current().map(fn, items)``: what analyses call.

    Parameters
    ----------
    fn : callable
    items : iterable
    label : str
    progress : bool, optional
    stop : callable, optional
        See :meth:`Executor.map`.

    Returns
    -------
    list
    """
    return current().map(fn, items, label=label, progress=progress, stop=stop)


def _threads(_):
    env = {k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")}
    try:
        from threadpoolctl import threadpool_info
        env["blas"] = [i.get("num_threads") for i in threadpool_info()]
    except ImportError:
        pass
    return env


def worker_threads(ex: Executor) -> list:
    """Each worker's BLAS thread settings (environment and, with threadpoolctl, the live
    pools) — what the nanny set.

    Parameters
    ----------
    ex : Executor

    Returns
    -------
    list of dict
    """
    if ex.client is None:
        return [_threads(None)]
    return list(ex.client.run(_threads, None).values())
