"""Computing a map: chains of warm-started points on any executor, checkpointed.

Work plan. The grid's points are cut into chains along the speed axis (all speeds of one
pressure and displacement, increasing); the first point of a chain starts from the model's
start values, each next one from the periodic state of the one before. The chains do not
depend on the number of workers, so a map is the same serial, on all cores or on a Dask
cluster (to round-off: every point's inputs are fixed). Each finished point is appended at
once to ``checkpoint-KEY.jsonl`` in the output folder (KEY: the rig's key, a hash of the spec
without its grid, the overrides and the built model's parameters and names); a rerun skips
the points found there and continues their chains from the stored states, so an interrupted
map resumes, and a larger grid reuses a smaller one.

A task is one point: when a point comes back, the next point of its chain is submitted with
that point's periodic state, so up to one task per chain is in flight and every finished
point reaches the checkpoint (and the progress bar: points done, failed, time left) at once.
The checkpoint is locked while a map writes it (a second map on it is refused).

Executors (``analysis.parallel``, one code path, ``concurrent.futures.Executor.submit``).
``workers=1``: in this process. ``workers=N`` (default: all cores, at most one per chain): a
``ProcessPoolExecutor`` (spawned processes) whose initializer builds the rig once per worker
and loads its integrator from the on-disk cache (or compiles it once); a worker ends by
itself when the map process is killed outright. (The rig is not pickled from the parent:
CasADi's unpickled output function gives another expression graph for the integrated means,
so another compiled integrator, and pool and inline runs would no longer be bit-identical.)
``scheduler=ADDR``: a ``dask.distributed.Client``; the rig is built once on every worker.
Any executor can be passed as ``executor``.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import time as _time

from tqdm import tqdm

from ..parallel import (InlineExecutor, ObjectPool, cores, dask_client, ignore_sigint,
                        watch_parent)
from ..rig import Rig
from ..rigspec import MapSpec, Point, load_map_spec
from ..grid import Grid
from .result import MapResult, checkpoint_path, open_checkpoint, read_checkpoint

__all__ = ["run_map", "solve_chain_serial"]


def _new_rig(payload: dict) -> Rig:
    rig = Rig(MapSpec.from_payload(payload))
    rig.runner()                          # compile the integrator now (jit: once per worker)
    return rig


_POOL = ObjectPool(_new_rig)              # rigs of this process, by spec payload


def _init_worker(payload: dict):
    """Worker initializer: build the rig once; Ctrl-C is the parent's; the worker ends when
    its parent is gone."""
    ignore_sigint()
    watch_parent()
    _POOL.release(payload, _POOL.checkout(payload))


def _solve_point(payload: dict, point: dict, start: dict | None) -> dict:
    """The task: one point of a chain, on a worker."""
    rig = _POOL.checkout(payload)
    try:
        return rig.solve(Point.from_dict(point), start)
    finally:
        _POOL.release(payload, rig)


def _failed_record(rig, pt, e) -> dict:
    """A worker that died, or a bug: recorded, the chain goes on."""
    return {"spec_key": rig.key, "key": pt.key, **pt.to_dict(), "start": "?",
            "converged": False, "periods": 0, "error": f"{type(e).__name__}: {e}",
            "values": {}, "traces": {}, "raw": {}, "xs_end": None, "zs_end": None,
            "wall": float("nan")}


class _MapRun:
    """One run of :func:`run_map`: the chains, their cursors, the tasks in flight."""

    def __init__(self, rig: Rig, grid: Grid, records: dict, ck, payload: dict):
        self.rig, self.grid, self.records, self.ck = rig, grid, records, ck
        self.payload = payload
        self.chains = grid.chains()
        self.todo = [pt for ch in self.chains for pt in ch if pt.key not in records]
        self.n_chains = sum(1 for ch in self.chains if any(pt.key not in records for pt in ch))
        self.cursors = [0] * len(self.chains)
        self.pending: dict = {}
        self.computed = 0
        self.n_failed = sum(1 for r in records.values() if not r.get("converged"))
        self.executor = self.own = self.client = self.bar = None
        self.n_workers = 1

    def open_executor(self, executor, workers, scheduler):
        if executor is not None:
            self.executor = executor
            self.n_workers = getattr(executor, "_max_workers", None) or workers or 1
            if isinstance(executor, InlineExecutor):
                _POOL.release(self.payload, self.rig)
            return
        if scheduler:
            self.client = dask_client(scheduler)
            self.client.run(_init_worker, self.payload)   # build the rig once on every worker
            self.executor = self.own = self.client.get_executor(pure=False)
            self.n_workers = len(self.client.scheduler_info().get("workers", {})) or 1
            return
        n = max(1, min(workers or cores(), max(self.n_chains, 1)))
        if n == 1 or not self.todo:
            self.executor = self.own = InlineExecutor()
            self.n_workers = 1
            _POOL.release(self.payload, self.rig)         # the caller's rig serves the tasks
            return
        self.executor = self.own = cf.ProcessPoolExecutor(
            n, mp_context=mp.get_context("spawn"), initializer=_init_worker,
            initargs=(self.payload,))
        self.n_workers = n

    def start_of(self, ci, i):
        """Warm start of point i of chain ci: the last converged point before it."""
        for j in range(i - 1, -1, -1):
            r = self.records.get(self.chains[ci][j].key)
            if r is not None and r.get("converged") and r.get("xs_end") is not None:
                return {"xs": r["xs_end"], "zs": r.get("zs_end"), "from": r["key"]}
        return None

    def advance(self, ci):
        """Submit the next unfinished point of chain ci, if any."""
        ch = self.chains[ci]
        while self.cursors[ci] < len(ch) and ch[self.cursors[ci]].key in self.records:
            self.cursors[ci] += 1
        if self.cursors[ci] < len(ch):
            pt = ch[self.cursors[ci]]
            f = self.executor.submit(_solve_point, self.payload, pt.to_dict(),
                                     self.start_of(ci, self.cursors[ci]))
            self.pending[f] = (ci, pt)

    def finish(self, f):
        ci, pt = self.pending.pop(f)
        try:
            rec = f.result()
        except Exception as e:     # noqa: BLE001
            rec = _failed_record(self.rig, pt, e)
        self.computed += 1
        self.records[pt.key] = rec
        self.ck.append(rec)
        if not rec.get("converged"):
            self.n_failed += 1
        if self.bar is not None:
            self.bar.set_postfix(failed=self.n_failed, refresh=False)
            self.bar.update(1)
        self.cursors[ci] += 1
        self.advance(ci)

    def loop(self):
        for ci in range(len(self.chains)):
            self.advance(ci)
            # the inline executor finishes at submit: record (and checkpoint) at once, so a
            # serial map runs chain after chain
            while isinstance(self.executor, InlineExecutor) and self.pending:
                self.finish(next(iter(self.pending)))
        while self.pending:
            ready = [f for f in self.pending if f.done()]
            if not ready:
                ready, _ = cf.wait(list(self.pending), timeout=0.5,
                                   return_when=cf.FIRST_COMPLETED)
            for f in list(ready):
                if f in self.pending:
                    self.finish(f)

    def interrupt(self):
        if isinstance(self.own, cf.ProcessPoolExecutor):
            # the pool's own workers, by their process objects; the pool then fails the
            # pending futures itself (BrokenProcessPool) and its threads end
            for p in list((getattr(self.own, "_processes", None) or {}).values()):
                p.terminate()
            self.own.shutdown(wait=True)
        else:
            for f in self.pending:
                f.cancel()
        self.own = None

    def close(self):
        self.ck.close()
        if self.bar is not None:
            self.bar.close()
        if self.own is not None:
            self.own.shutdown(wait=True)
        if self.client is not None:
            self.client.close()
        _POOL.forget(self.payload, self.rig)     # the caller's rig is the caller's again


def run_map(spec, grid=None, out=None, *, workers: int | None = None,
            scheduler: str | None = None, executor: cf.Executor | None = None,
            progress: bool = True, retry_failed: bool = False, overrides: dict | None = None,
            rig: Rig | None = None) -> MapResult:
    """Compute a map. ``spec``: a :class:`MapSpec` or a path for :func:`load_map_spec`;
    ``grid``: anything :meth:`Grid.parse` takes (default: the spec's grid, else the seed's);
    ``out``: folder for the checkpoint and (``MapResult.save``) the results - without it
    nothing is written and nothing resumes. ``stats`` of the result: computed, skipped,
    failed, workers, wall_s, points_per_s."""
    t_start = _time.perf_counter()
    if not isinstance(spec, MapSpec):
        spec = load_map_spec(spec, overrides=overrides)
    rig = rig or Rig(spec)
    grid = Grid.parse(grid, rig.default_grid)
    rig.check_grid(grid)
    cp_path = checkpoint_path(out, rig.key) if out is not None else None
    ck = open_checkpoint(cp_path)             # locked: no second map on this checkpoint
    done = read_checkpoint(cp_path, rig.key) if cp_path is not None else {}
    wanted = {pt.key for pt in grid.points()}
    done = {k: r for k, r in done.items() if k in wanted and
            (r.get("converged") or not retry_failed)}
    run = _MapRun(rig, grid, dict(done), ck, spec.payload())
    try:
        run.open_executor(executor, workers, scheduler)
        if progress:
            run.bar = tqdm(total=grid.size, initial=grid.size - len(run.todo), unit="pt",
                           desc=rig.model.flat.circuit.name, dynamic_ncols=True)
        run.loop()
    except KeyboardInterrupt:
        run.interrupt()
        raise
    finally:
        run.close()
    wall = _time.perf_counter() - t_start
    stats = {"computed": run.computed, "skipped": grid.size - len(run.todo),
             "failed": run.n_failed, "workers": run.n_workers, "wall_s": wall,
             "points_per_s": run.computed / wall if wall > 0 else float("nan"),
             "spec_key": rig.key, "checkpoint": str(cp_path) if cp_path else None,
             "executor": "dask" if scheduler else type(run.executor).__name__}
    return MapResult(rig.model.flat.circuit.name, grid, rig.units(), rig.trace_units(),
                     run.records, stats, rig.mode, rig.periodic["n_per_period"],
                     rig.periodic["period"])


def solve_chain_serial(rig: Rig, points, start=None):
    """Reference: a chain of points run one after the other in this process with the rig's
    PeriodicRunner (each from the previous periodic state) - what a map computes."""
    out = []
    for pt in points:
        rec = rig.solve(pt, start)
        out.append(rec)
        if rec["converged"]:
            start = {"xs": rec["xs_end"], "zs": rec["zs_end"], "from": rec["key"]}
    return out
