"""Executors, worker processes and checkpoints: one code path for in-process, all-core and
Dask-cluster runs of maps and calibrations.

``workers`` 0 or 1: in this process (:class:`InlineExecutor`: each task runs at submit).
``workers=N`` (default: the cores this process may use): a ``ProcessPoolExecutor`` (spawn
context) whose initializer builds the model once per worker. ``scheduler=ADDR``: a
``dask.distributed.Client`` (``client.get_executor()``, a ``concurrent.futures`` executor);
every Dask worker builds the model once (``client.run``; the netlist must be readable
there, and use one thread per worker process: SUNDIALS' messages are captured through file
descriptor 2, which threads would share). Results never depend on the executor: every task
is a pure function of its inputs.

A worker ends by itself when the process that started it is killed outright
(:func:`watch_parent`), and :class:`JsonlCheckpoint` appends each finished task at once
(fsync'd, locked: one writer), so an interrupted run resumes without recomputing.
"""
from __future__ import annotations

import concurrent.futures as cf
import json
import multiprocessing as mp
import os
import signal
import threading
import time as _time
from contextlib import contextmanager
from pathlib import Path

from hydrospice.ports.errors import HydrospiceError

try:                                      # POSIX: one writer per checkpoint
    import fcntl
except ImportError:                       # pragma: no cover
    fcntl = None

__all__ = ["InlineExecutor", "cores", "make_executor", "watch_parent", "ignore_sigint",
           "ObjectPool", "JsonlCheckpoint", "read_jsonl"]


class InlineExecutor(cf.Executor):
    """Runs each task at submit, in this process (workers=1): the same code path."""

    def submit(self, fn, /, *args, **kwargs):
        f = cf.Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as e:       # noqa: BLE001  (KeyboardInterrupt goes to the caller)
            if isinstance(e, KeyboardInterrupt):
                raise
            f.set_exception(e)
        return f


def cores() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:       # pragma: no cover
        return os.cpu_count() or 1


def dask_client(scheduler: str):
    try:
        from distributed import Client
    except ImportError:
        raise HydrospiceError("--scheduler needs dask.distributed (pip install "
                              "\"dask[distributed]\")") from None
    return Client(scheduler)


@contextmanager
def make_executor(workers: int | None = None, scheduler: str | None = None,
                  initializer=None, initargs=()):
    """``with make_executor(...) as (executor, n_workers):`` - see the module docstring."""
    if scheduler:
        client = dask_client(scheduler)
        try:
            if initializer is not None:
                client.run(initializer, *initargs)
            n = len(client.scheduler_info().get("workers", {})) or 1
            yield client.get_executor(pure=False), n
        finally:
            client.close()
        return
    n = cores() if workers is None else int(workers)
    if n <= 1:
        yield InlineExecutor(), 1
        return
    ex = cf.ProcessPoolExecutor(n, mp_context=mp.get_context("spawn"), initializer=initializer,
                                initargs=tuple(initargs))
    try:
        yield ex, n
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


_WATCHING = []


def watch_parent(period=1.0):
    """A worker whose parent process was killed outright (SIGKILL, no clean-up) ends itself
    instead of waiting for tasks forever: a daemon thread checks the parent process."""
    if _WATCHING:
        return
    ppid = os.getppid()

    def watch():
        while True:
            _time.sleep(period)
            if os.getppid() != ppid:
                os._exit(3)
    t = threading.Thread(target=watch, daemon=True, name="hydrospice-parent-watch")
    t.start()
    _WATCHING.append(t)


def ignore_sigint():
    """In a worker: Ctrl-C is the parent's to handle."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except (ValueError, OSError):        # not the main thread (dask)
        pass


class ObjectPool:
    """Built objects (rigs with their compiled integrators) kept per key in this process: a
    thread that finds every one in use builds another (a CasADi integrator is not shared
    between threads)."""

    def __init__(self, factory):
        self.factory = factory
        self._free: dict = {}
        self._lock = threading.Lock()

    @staticmethod
    def key_of(payload) -> str:
        return json.dumps(payload, sort_keys=True, default=str)

    def checkout(self, payload):
        k = self.key_of(payload)
        with self._lock:
            free = self._free.setdefault(k, [])
            if free:
                return free.pop()
        return self.factory(payload)

    def release(self, payload, obj):
        with self._lock:
            self._free.setdefault(self.key_of(payload), []).append(obj)

    def forget(self, payload, obj):
        """``obj`` is the caller's again (no task may take it)."""
        with self._lock:
            free = self._free.get(self.key_of(payload), [])
            if obj in free:
                free.remove(obj)


def read_jsonl(path: Path, keep) -> dict:
    """Records of a checkpoint for which ``keep(record)`` holds, by their ``key`` (a line
    torn by an interrupt is skipped)."""
    recs = {}
    if path is None or not Path(path).is_file():
        return recs
    with open(path) as f:
        for line in f:
            try:
                r = json.loads(line)
            except ValueError:
                continue
            if isinstance(r, dict) and "key" in r and keep(r):
                recs[r["key"]] = r
    return recs


class JsonlCheckpoint:
    """Append-only JSON-lines file of finished tasks, locked while a run writes it."""

    def __init__(self, path: Path | None, busy_message="another run is writing {path}",
                 error=HydrospiceError):
        self.path = path
        self.f = None
        if path is None:
            return
        path.parent.mkdir(parents=True, exist_ok=True)
        self.f = open(path, "ab+")
        if fcntl is not None:
            try:
                fcntl.flock(self.f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                self.f.close()
                raise error(busy_message.format(path=path)) from None
        end = self.f.seek(0, os.SEEK_END)
        if end > 0:                   # a line torn by an interrupt: start a new one
            self.f.seek(end - 1)
            if self.f.read(1) != b"\n":
                self.f.write(b"\n")

    def append(self, rec):
        if self.f is None:
            return
        self.f.write((json.dumps(rec) + "\n").encode())
        self.f.flush()
        os.fsync(self.f.fileno())

    def close(self):
        if self.f is not None:
            self.f.close()
