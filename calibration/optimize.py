"""The optimiser: pymoo's GA (one objective) or NSGA-II (eta_v and eta_hm as two objectives),
driven by ask and tell so that the evaluation is ours (parallel, cached) and the whole
algorithm state - population, offspring, generation counter and its numpy Generator - can
be pickled after every generation.

Several *jobs* (one GA each: the first level has one per calibration point) advance in
lockstep: each generation asks every unfinished job for its offspring, evaluates all of
them in one batch (so the executor sees the whole first level at once), tells each job its
objectives, then writes the checkpoint. Resuming loads the pickled algorithms and goes on
with the next generation: the result is the one of an uninterrupted run with the same seed
(the RNG state is in the pickle; every evaluation is a pure function of its inputs).

Variables are normalised to [0, 1] (x = (theta - lower) / (upper - lower)).

Local refinement (``refine: nelder-mead | l-bfgs-b``): ``scipy.optimize.minimize`` from the
GA's best, within the bounds, at most ``refine_maxfev`` objective evaluations; reported
beside the GA's result, kept only when it is better.
"""
from __future__ import annotations

import importlib
import io
import pickle
import types
from dataclasses import dataclass, field

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.soo.nonconvex.ga import GA
from pymoo.core.evaluator import Evaluator as PymooEvaluator
from pymoo.core.problem import Problem
from pymoo.problems.static import StaticProblem
from pymoo.termination import get_termination
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting
from scipy.optimize import least_squares, minimize

from .evaluate import PENALTY, relative_errors

__all__ = ["Job", "make_algorithm", "dumps", "loads", "run_jobs", "refine_job"]


# ====================================================================== pickling
def _lookup(module, qualname):
    obj = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


class _Pickler(pickle.Pickler):
    """pymoo decorates some operators' functions with a closure that hides their name
    (``default_random_state``); pickle them by the module attribute they replaced."""

    def reducer_override(self, obj):
        if isinstance(obj, types.FunctionType) and "<locals>" in obj.__qualname__ and \
                obj.__closure__:
            for cell in obj.__closure__:
                try:
                    f = cell.cell_contents
                except ValueError:
                    continue
                if isinstance(f, types.FunctionType) and "<locals>" not in f.__qualname__:
                    try:
                        if _lookup(f.__module__, f.__qualname__) is obj:
                            return _lookup, (f.__module__, f.__qualname__)
                    except (AttributeError, ImportError):
                        pass
        return NotImplemented


def dumps(obj) -> bytes:
    b = io.BytesIO()
    _Pickler(b, protocol=pickle.HIGHEST_PROTOCOL).dump(obj)
    return b.getvalue()


def loads(data: bytes):
    return pickle.loads(data)


# ====================================================================== jobs
@dataclass
class Job:
    """One GA: free parameters (indices into the problem's parameters) over some points."""
    name: str
    points: list                 # operating indices
    free: list                   # parameter indices optimised here
    base: np.ndarray             # full theta: values of the parameters not optimised here
    lower: np.ndarray            # bounds of the free ones
    upper: np.ndarray
    effs: list                   # efficiencies in the objective
    pareto: bool = False
    seed: int = 1
    alg: object = None           # the pymoo algorithm (state)
    history: list = field(default_factory=list)    # per generation: {gen, best, evals}
    done: bool = False
    evals: int = 0
    result: dict = field(default_factory=dict)

    def theta(self, x):
        th = self.base.copy()
        th[self.free] = self.lower + np.clip(x, 0.0, 1.0) * (self.upper - self.lower)
        return th

    def x_of(self, theta):
        return (np.asarray(theta)[self.free] - self.lower) / (self.upper - self.lower)

    @property
    def n_obj(self):
        return len(self.effs) if self.pareto else 1


def make_algorithm(job: Job, population: int, generations: int):
    n = len(job.free)
    box = Problem(n_var=n, n_obj=job.n_obj, xl=np.zeros(n), xu=np.ones(n))
    if job.pareto:
        alg = NSGA2(pop_size=population)
    else:
        alg = GA(pop_size=population, eliminate_duplicates=True)
    alg.setup(box, termination=get_termination("n_gen", generations), seed=job.seed)
    return alg


def objectives(evaluator, job: Job, X, pts):
    """F (len(X) x n_obj) of Eq. 36-39 over the job's points; also the per-point errors."""
    reqs = [(job.theta(x), k) for x in X for k in job.points]
    res = evaluator.evaluate(reqs, effs=job.effs)
    return _fold(job, X, res, pts)


def _fold(job, X, res, pts):
    F = np.zeros((len(X), job.n_obj))
    per = []
    it = iter(res)
    for i in range(len(X)):
        errs = []
        for k in job.points:
            e = relative_errors(next(it), pts[k])
            errs.append(e)
        per.append(errs)
        sums = [sum(e[name] for e in errs if e[name] is not None) for name in job.effs]
        if job.pareto:
            F[i] = sums
        else:
            F[i, 0] = sum(sums)
    return F, per


def run_jobs(jobs, evaluator, pts, *, checkpoint=None, progress=None, label=""):
    """Advance every unfinished job to its termination, in lockstep. ``checkpoint(jobs)``
    is called after every generation; ``progress`` is a tqdm bar (one step a generation)."""
    while True:
        active = [j for j in jobs if not j.done]
        if not active:
            break
        asks = []
        reqs = []
        for j in active:
            pop = j.alg.ask()
            X = pop.get("X")
            asks.append((j, pop, X))
            reqs += [(j.theta(x), k) for x in X for k in j.points]
        res = evaluator.evaluate(reqs, effs=sorted({e for j in active for e in j.effs}))
        pos = 0
        for j, pop, X in asks:
            n = len(X) * len(j.points)
            F, _ = _fold(j, X, res[pos:pos + n], pts)
            pos += n
            PymooEvaluator(skip_already_evaluated=False).eval(
                StaticProblem(j.alg.problem, F=F), pop)
            j.alg.tell(infills=pop)
            j.evals += len(X)
            best = best_of(j)
            j.history.append({"gen": int(j.alg.n_iter - 1), "best": float(best[1]),
                              "evals": j.evals})
            if not j.alg.has_next():
                j.done = True
                j.result = {"x": best[0].tolist(), "F": float(best[1]),
                            "theta": j.theta(best[0]).tolist()}
        if checkpoint is not None:
            checkpoint(jobs)
        if progress is not None:
            bests = [j.history[-1]["best"] for j in jobs if j.history]
            progress.set_postfix_str(f"{label}best {min(bests):.4g}" + (
                f" worst {max(bests):.4g}" if len(bests) > 1 else ""), refresh=False)
            progress.update(1)
    return jobs


def best_of(job: Job):
    """(x, objective) of the job's best so far; for NSGA-II the front member with the least
    sum of the objectives."""
    alg = job.alg
    pop = alg.pop if job.pareto else alg.opt
    X = pop.get("X")
    F = pop.get("F")
    s = F.sum(axis=1)
    i = int(np.argmin(s))
    return np.asarray(X[i], float), float(s[i])


def front_of(job: Job):
    if not job.pareto:
        return None
    X, F = job.alg.pop.get("X"), job.alg.pop.get("F")
    idx = NonDominatedSorting().do(F, only_non_dominated_front=True)
    return [{"theta": job.theta(X[i]).tolist(), "F": F[i].tolist()} for i in idx]


def residuals(evaluator, job: Job, X, pts):
    """Signed relative errors (eta_sim - eta_exp) / eta_exp of the job's points and
    efficiencies for each row of X, in ONE batch of requests (the executor simulates the
    rows' missing trajectories in parallel; rows that change only output-only or algebraic
    parameters are served by the fast path): array (len(X), n_residuals)."""
    reqs = [(job.theta(x), k) for x in X for k in job.points]
    res = evaluator.evaluate(reqs, effs=job.effs)
    out = []
    it = iter(res)
    for _ in range(len(X)):
        r = []
        for k in job.points:
            rr = next(it)
            for e in job.effs:
                exp = getattr(pts[k], e)
                if exp is None:
                    continue
                sim = rr.get(e)
                r.append(PENALTY if sim is None or not np.isfinite(sim) else (sim - exp) / exp)
        out.append(r)
    return np.array(out, float)


def _least_squares(job, evaluator, pts, x0, maxfev):
    """Trust-region least squares (scipy ``least_squares``, 'trf', bounds [0, 1]) on the
    relative errors; the Jacobian by forward differences, every column of it in one batch.
    ``maxfev`` counts residual vectors (a Jacobian costs n of them)."""
    n = len(x0)
    h = 5e-3
    count = {"n": 0}
    memo = {}

    def fun(x):
        x = np.clip(np.asarray(x, float), 0.0, 1.0)
        k = x.tobytes()
        if k not in memo:
            memo[k] = residuals(evaluator, job, [x], pts)[0]
            count["n"] += 1
        return memo[k]

    def jac(x):
        x = np.clip(np.asarray(x, float), 0.0, 1.0)
        r0 = fun(x)
        steps = np.where(x + h <= 1.0, h, -h)
        XX = [x + steps[i] * np.eye(n)[i] for i in range(n)]
        R = residuals(evaluator, job, XX, pts)
        count["n"] += n
        return ((R - r0[None, :]) / steps[:, None]).T

    iters = max(1, maxfev // (n + 1))
    r = least_squares(fun, x0, jac=jac, bounds=(0.0, 1.0), method="trf", max_nfev=iters,
                      x_scale=1.0, xtol=1e-6, ftol=1e-8, gtol=1e-8)
    return np.clip(r.x, 0.0, 1.0), count["n"], r


def refine_job(job: Job, evaluator, pts, method: str, maxfev: int):
    """scipy.optimize from the job's GA best (``minimize``: nelder-mead, l-bfgs-b; or
    ``least_squares`` on the relative errors); returns a dict (x, F, theta, nfev,
    improved). F is always the job's objective (Eq. 36-39)."""
    x0 = np.asarray(job.result["x"], float)
    f0 = job.result["F"]
    cache = {}

    def f(x):
        x = np.clip(np.asarray(x, float), 0.0, 1.0)
        k = x.tobytes()
        if k not in cache:
            F, _ = objectives(evaluator, job, [x], pts)
            cache[k] = float(F[0].sum())
        return cache[k]

    bounds = [(0.0, 1.0)] * len(x0)
    if method == "least-squares":
        x, nres, _ = _least_squares(job, evaluator, pts, x0, maxfev)
        fx = f(x)
        return {"method": method, "x": x.tolist(), "F": float(fx),
                "theta": job.theta(x).tolist(), "nfev": int(nres), "improved": bool(fx < f0),
                "F_ga": f0}
    if method == "nelder-mead":
        r = minimize(f, x0, method="Nelder-Mead", bounds=bounds,
                     options={"maxfev": maxfev, "xatol": 1e-5, "fatol": 1e-9,
                              "initial_simplex": _simplex(x0)})
    else:
        r = minimize(f, x0, method="L-BFGS-B", bounds=bounds,
                     options={"maxfun": maxfev, "eps": 1e-4})
    x = np.clip(r.x, 0, 1)
    fx = f(x)
    better = fx < f0
    return {"method": method, "x": x.tolist(), "F": float(fx), "theta": job.theta(x).tolist(),
            "nfev": len(cache), "improved": bool(better), "F_ga": f0}


def _simplex(x0, step=0.05):
    n = len(x0)
    S = [x0.copy()]
    for i in range(n):
        v = x0.copy()
        v[i] = v[i] + step if v[i] + step <= 1.0 else v[i] - step
        S.append(v)
    return np.array(S)
