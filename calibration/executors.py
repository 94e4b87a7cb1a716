"""Executors for a calibration: those of ``analysis.parallel`` (one code path with maps).

``workers`` 0 or 1: in this process (``InlineExecutor``: each task runs at submit).
``workers=N`` (default: the cores this process may use): a ``ProcessPoolExecutor``
(spawn context) whose initializer builds the rig's model once per worker. ``scheduler=ADDR``:
a ``dask.distributed.Client`` (``client.get_executor()``, a ``concurrent.futures`` executor);
every Dask worker builds the model on first use (the netlist must be readable there).
Results never depend on the executor: every task is a pure function of its inputs
(see ``rig.py``: evaluations start from fixed reference states).
"""
from __future__ import annotations

import importlib.util
from contextlib import contextmanager

from hydrospice.analysis import parallel
from hydrospice.analysis.parallel import InlineExecutor, cores  # noqa: F401

from .problem import ProblemError


@contextmanager
def make_executor(workers: int | None = None, scheduler: str | None = None,
                  initializer=None, initargs=()):
    """``with make_executor(...) as (executor, n_workers):`` - see the module docstring; a
    missing dask.distributed is a :class:`ProblemError`."""
    if scheduler and importlib.util.find_spec("distributed") is None:
        raise ProblemError("--scheduler needs dask.distributed (pip install "
                           "\"dask[distributed]\")")
    with parallel.make_executor(workers, scheduler, initializer, initargs) as pair:
        yield pair
