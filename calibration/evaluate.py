"""Populations of parameter sets over operating points: parallel simulations, the
trajectory cache and the output-only fast path.

``Evaluator.evaluate(requests)`` takes (theta, point) pairs. For each, the model's parameter
vector is the point's (operating point, fixed parameters) with the free parameters written
to their targets. Its *trajectory key* is the point and the values of the parameters that
can change the trajectory (``CalRig.cache_mask``: Jacobian sparsity, see ``fastpath.py``).
Requests whose key has a stored trajectory cost no integration: their outputs are evaluated
on it (vectorised over every request that shares it). The other keys are simulated once
each, in parallel on the executor, and stored (LRU, ``cache_size`` trajectories).

Because an evaluation is a pure function of (point, parameters) - it starts from the point's
reference state, never from a previous candidate - the cache and the schedule change the
cost, not the numbers.
"""
from __future__ import annotations

import time as _time
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .rig import Traj, cold_start, simulate_task

#: relative error charged for an efficiency that could not be simulated (a failed point)
PENALTY = 10.0


@dataclass
class Reference:
    xs: np.ndarray
    zs: np.ndarray
    t_end: float
    periods: int
    converged: bool
    error: str | None = None
    Z: np.ndarray | None = None     # z(t) over the reference's last period (Newton's start
    #                                 for ODE-alone evaluations)


@dataclass
class EvalStats:
    requests: int = 0
    simulated: int = 0
    fast: int = 0              # requests served by a trajectory simulated for other values
    repeated: int = 0          # requests identical to an earlier one
    sim_wall: float = 0.0      # seconds of integration (summed over workers)
    wall: float = 0.0          # seconds spent in evaluate()
    failed: int = 0

    def as_dict(self):
        return dict(self.__dict__)


class Evaluator:
    def __init__(self, rig, params, ops, executor, n_workers=1, *, fast_path=True,
                 cache=True, cache_size=4096):
        self.rig = rig
        self.spec = rig.spec
        self.ref = rig.ref
        self.params = params
        self.ops = ops
        self.executor = executor
        self.n_workers = n_workers
        m = rig.model
        self.targets = [np.array([m.param_index(t) for t in ps.targets], int) for ps in params]
        self.mask = rig.cache_mask() if fast_path else np.ones(len(m.param_names), bool)
        self.use_cache = bool(cache)
        self.cache: OrderedDict = OrderedDict()
        self.cache_size = int(cache_size)
        self.refs: dict[int, Reference] = {}
        self.stats = EvalStats()
        self._seen: set = set()

    # ------------------------------------------------------------------ vectors
    def p_of(self, k, theta):
        p = self.ops[k].p.copy()
        for j, idx in enumerate(self.targets):
            p[idx] = theta[j]
        return p

    # ------------------------------------------------------------------ references
    def references(self, theta_ref, progress=None):
        """The periodic state of every point at ``theta_ref`` (cold start, converged to
        ``reference_tol``): where every evaluation of that point starts."""
        todo = [k for k in range(len(self.ops)) if k not in self.refs]
        futs = []
        for k in todo:
            op = self.ops[k]
            p = self.p_of(k, theta_ref)
            xs, zs = cold_start(self.rig, p)
            # an ODE-alone model's references: CVODES to periodic state, then z(t) by
            # Newton along the last period (cheap); confirmations run IDAS
            futs.append((k, self.executor.submit(simulate_task, self.ref, p, op.T, xs, zs,
                                                 0.0, True, not self.rig.ode_alone,
                                                 self.rig.scales(op, p))))
        for k, f in futs:
            tr: Traj = f.result()
            self.refs[k] = Reference(tr.xs_end, tr.zs_end, tr.t_end, tr.periods, tr.converged,
                                     tr.error, tr.Z if tr.error is None else None)
            if progress is not None:
                progress.update(1)
        return self.refs

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, requests, effs=None):
        """requests: list of (theta, k). Returns a list of result dicts (``CalRig.
        efficiencies``: eta_v, eta_hm, converged, change, error). ``effs``: the efficiencies
        wanted (default both; the others come back NaN - an ODE-alone trajectory's
        algebraic unknowns are then solved only when an output needs them)."""
        tic = _time.perf_counter()
        st = self.stats
        st.requests += len(requests)
        ps, keys = [], []
        for theta, k in requests:
            p = self.p_of(k, np.asarray(theta, float))
            ps.append(p)
            key = (k, p[self.mask].tobytes())
            keys.append(key)
            full = (k, p.tobytes())
            if full in self._seen:
                st.repeated += 1
            elif key in self.cache or key in keys[:-1]:
                st.fast += 1
            self._seen.add(full)
        # simulate each missing key once (without the cache: every request)
        submit = []
        if self.use_cache:
            local = {}
            for key, p in zip(keys, ps):
                if key not in self.cache and key not in local:
                    local[key] = len(submit)
                    submit.append((key, p))
        else:
            submit = list(zip(keys, ps))
        futs = []
        for key, p in submit:
            k = key[0]
            ref, op = self.refs[k], self.ops[k]
            futs.append(self.executor.submit(simulate_task, self.ref, p, op.T, ref.xs, ref.zs,
                                             ref.t_end))
        new = []
        for (key, p), fut in zip(submit, futs):
            tr = fut.result()
            st.simulated += 1
            st.sim_wall += tr.wall
            st.failed += tr.error is not None
            new.append(tr)
        groups: dict = {}
        if self.use_cache:
            fresh = {key: tr for (key, _), tr in zip(submit, new)}
            for key, tr in fresh.items():
                self.cache[key] = tr
            for i, key in enumerate(keys):
                tr = fresh.get(key) or self.cache[key]
                groups.setdefault(key, (tr, key[0], []))[2].append(i)
            for key in dict.fromkeys(keys):
                if key in self.cache:
                    self.cache.move_to_end(key)
            while len(self.cache) > self.cache_size:
                self.cache.popitem(last=False)
        else:
            for i, tr in enumerate(new):
                groups[i] = (tr, keys[i][0], [i])
        out = [None] * len(requests)
        for gk, (tr, k, idx) in groups.items():
            P = np.stack([ps[i] for i in idx], axis=1)
            res = self.rig.efficiencies(self.ops[k], tr, P, need=effs,
                                        z_guess=self.refs[k].Z)
            for i, r in zip(idx, res):
                out[i] = r
        st.wall += _time.perf_counter() - tic
        return out

    def trajectory(self, theta, k, converge=False):
        """A single simulation outside the cache (confirmations): (Traj, result dict)."""
        p = self.p_of(k, np.asarray(theta, float))
        op = self.ops[k]
        ref = self.refs[k]
        tr = self.executor.submit(simulate_task, self.ref, p, op.T, ref.xs, ref.zs,
                                  ref.t_end, converge, None, self.rig.scales(op, p)).result()
        return tr, self.rig.efficiencies(op, tr, p)[0]

    def confirm(self, thetas_by_point, progress=None):
        """Full simulations (periodic convergence to ``reference_tol`` from the reference
        state) of one parameter set per point: {k: result dict}."""
        futs = []
        for k, theta in thetas_by_point.items():
            p = self.p_of(k, np.asarray(theta, float))
            op = self.ops[k]
            ref = self.refs[k]
            futs.append((k, p, self.executor.submit(simulate_task, self.ref, p, op.T, ref.xs,
                                                    ref.zs, ref.t_end, True, None,
                                                    self.rig.scales(op, p))))
        out = {}
        for k, p, f in futs:
            tr = f.result()
            r = self.rig.efficiencies(self.ops[k], tr, p)[0]
            r["periods"] = tr.periods
            r["converged"] = tr.converged
            r["solver"] = tr.solver
            out[k] = r
            if progress is not None:
                progress.update(1)
        return out


def relative_errors(result: dict, point) -> dict:
    """Eq. 36-37 at one point: |eta_exp - eta_sim| / eta_exp (PENALTY where the simulation
    failed; None where the point has no measured value)."""
    out = {}
    for e in ("eta_v", "eta_hm"):
        exp = getattr(point, e)
        if exp is None:
            out[e] = None
            continue
        sim = result.get(e)
        if sim is None or not np.isfinite(sim):
            out[e] = PENALTY
        else:
            out[e] = abs(exp - sim) / exp
    return out
