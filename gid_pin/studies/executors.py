"""Where the independent runs of a study go: this process, local processes, or a Dask cluster.

An :class:`Executor` maps a worker function over plain-data specs and returns the outcomes
in the order of the specs.  The sweep (:mod:`gid_pin.studies.sweep`) and the robustness matrix
(:mod:`gid_pin.studies.robustness`) use the same three:

- :class:`SerialExecutor`: one after the other, in this process;
- :class:`LocalPoolExecutor`: a process pool on this machine's cores;
- :class:`DaskExecutor`: Dask distributed, on a scheduler at an address, or on a
  ``LocalCluster`` it starts on 127.0.0.1.  A worker needs only ``pip install gid_pin[dask]``:
  the specs carry the URDF and config bytes (:class:`gid_pin.studies.inputs.InputFiles`).

A run that raises becomes a failed outcome with its message (:func:`guarded`), so one bad run
does not stop a study.  A worker that dies mid-run is Dask's to handle: the scheduler runs its
task again elsewhere.
"""

from __future__ import annotations

import functools
import logging
import os
import signal
import threading
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any, Protocol

from ..errors import GIDError

#: ``--executor`` values
EXECUTORS = ("local", "serial", "dask")


class Executor(Protocol):
    """Runs a batch of specs; results come back in the order of the specs."""

    def map(self, fn: Callable[[Any], Any], specs: Sequence[Any]) -> list[Any]: ...


def _call_guarded(fn: Callable[[Any], Any], spec: Any) -> Any:
    try:
        return fn(spec)
    except Exception as exc:  # noqa: BLE001 - any failure of one run is that run's outcome, not the study's end
        where = traceback.extract_tb(exc.__traceback__)[-1]
        why = f"{type(exc).__name__}: {exc}" if not isinstance(exc, GIDError) else str(exc)
        return spec.failed(f"{why} (at {os.path.basename(where.filename)}:{where.lineno})")


def guarded(fn: Callable[[Any], Any]) -> Callable[[Any], Any]:
    """``fn`` whose exceptions become ``spec.failed(message)`` (picklable: a partial of top-level functions)."""
    return functools.partial(_call_guarded, fn)


@dataclass
class SerialExecutor:
    """Runs every spec in this process, one after the other."""

    progress: Callable[[float], None] | None = None

    def map(self, fn, specs):
        out = []
        for k, s in enumerate(specs):
            out.append(fn(s))
            if self.progress:
                self.progress((k + 1) / len(specs))
        return out


@dataclass
class LocalPoolExecutor:
    """Runs specs in a pool of ``jobs`` local processes (default: one per core)."""

    jobs: int | None = None
    progress: Callable[[float], None] | None = None

    def map(self, fn, specs):
        jobs = self.jobs or os.cpu_count() or 1
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = [pool.submit(fn, s) for s in specs]
            out = []
            try:
                for k, f in enumerate(futures):
                    out.append(f.result())
                    if self.progress:
                        self.progress((k + 1) / len(specs))
            except BaseException:  # Ctrl-C: the runs not started are not started
                for f in futures:
                    f.cancel()
                raise
        return out


def _distributed():
    try:
        import distributed
    except ImportError:
        raise GIDError("--executor dask needs Dask distributed: pip install 'gid_pin[dask]'") from None
    return distributed


@dataclass
class DaskExecutor:
    """Runs specs as Dask futures, on ``scheduler`` (``tcp://HOST:PORT``) or on a LocalCluster on 127.0.0.1.

    ``workers``: the LocalCluster's worker processes (default: one per core; one thread each).
    ``timeout``: seconds to reach the scheduler before a one-line error.  ``retries``: how often
    a task that raised is tried again (a run's own failure is an outcome, see :func:`guarded`;
    a dead worker's task is rescheduled by Dask in any case).
    """

    scheduler: str | None = None
    workers: int | None = None
    progress: Callable[[float], None] | None = None
    timeout: float = 10.0
    retries: int = 1
    client: Any = None  #: a ``distributed.Client`` of the caller's, used as it is and left open

    def start(self):
        """A connected ``distributed.Client`` (and the LocalCluster it owns, or None)."""
        dd = _distributed()
        cluster = None
        try:
            if self.scheduler is None:
                cluster = dd.LocalCluster(n_workers=self.workers or os.cpu_count() or 1, threads_per_worker=1,
                                          processes=True, host="127.0.0.1", dashboard_address=None,
                                          silence_logs=logging.ERROR)  # fmt: skip
                client = dd.Client(cluster, timeout=f"{self.timeout}s")
            else:
                client = dd.Client(self.scheduler, timeout=f"{self.timeout}s")
        except (OSError, TimeoutError, ValueError) as exc:
            if cluster is not None:
                cluster.close()
            where = self.scheduler or "a LocalCluster on 127.0.0.1"
            why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise GIDError(f"--scheduler {where}: cannot reach the Dask scheduler within {self.timeout:g} s "
                           f"({why})") from None  # fmt: skip
        return client, cluster

    def map(self, fn, specs):
        dd = _distributed()
        own = self.client is None
        client, cluster = _start_uninterrupted(self.start) if own else (self.client, None)
        futures = []
        try:
            futures = client.map(fn, list(specs), pure=False, retries=self.retries)
            for k, _ in enumerate(dd.as_completed(futures)):
                if self.progress:
                    self.progress((k + 1) / len(futures))
            return client.gather(futures)
        except BaseException:  # Ctrl-C, SIGTERM: nothing keeps running on the cluster
            if futures:
                client.cancel(futures)
            raise
        finally:
            if own:
                client.close()
                if cluster is not None:
                    cluster.close()


def _start_uninterrupted(start):
    """Run ``start()`` with Ctrl-C and SIGTERM held until it returns (Dask's start-up does not survive an
    interrupt: it leaves a half-started cluster), then act on them: close what started, and raise."""
    if threading.current_thread() is not threading.main_thread():
        return start()
    pending: list[int] = []
    # only signals that would interrupt are held (an ignored SIGINT stays ignored)
    sigs = [sig for sig in (signal.SIGINT, signal.SIGTERM) if callable(signal.getsignal(sig))]
    old = {sig: signal.signal(sig, lambda signum, frame: pending.append(signum)) for sig in sigs}
    try:
        client, cluster = start()
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
    if pending:
        client.close()
        if cluster is not None:
            cluster.close()
        old[pending[0]](pending[0], None)  # gid-sim's SIGTERM handler raises Terminated, Python's SIGINT one
        raise KeyboardInterrupt  # KeyboardInterrupt; a handler that returns still ends the map
    return client, cluster


def make_executor(kind: str, jobs: int | None = None, scheduler: str | None = None,
                  progress: Callable[[float], None] | None = None) -> Executor:  # fmt: skip
    """The executor of ``--executor KIND`` (``--jobs`` sizes the local pool and the LocalCluster)."""
    if kind not in EXECUTORS:
        raise GIDError(f"--executor: expected one of {', '.join(EXECUTORS)}, got {kind!r}")
    if scheduler is not None and kind != "dask":
        raise GIDError("--scheduler: only with --executor dask")
    if kind == "serial":
        return SerialExecutor(progress)
    if kind == "local":
        return LocalPoolExecutor(jobs, progress)
    _distributed()  # a missing extra is an error before any work
    return DaskExecutor(scheduler, jobs, progress)


__all__ = ["DaskExecutor", "EXECUTORS", "Executor", "LocalPoolExecutor", "SerialExecutor", "guarded",
           "make_executor"]  # fmt: skip
