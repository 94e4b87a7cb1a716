"""Time integration of a transient: variable-order, variable-step BDF from SUNDIALS through
CasADi, on one output grid.

The assembled model is ``d xs/dt = ode(t, xs, zs, p)``, ``0 = alg(t, xs, zs, p)`` (scaled).
When the reduced system has no algebraic unknowns left (the usual case after causalisation:
valve plates, orifices and gaps are explicit), CVODES' BDF (orders 1-5, Newton with the exact
sparse Jacobian from CasADi's AD) integrates it; otherwise IDAS, the DAE form of the same BDF
family. Both are the methods of Hindmarsh et al., "SUNDIALS: Suite of nonlinear and
differential/algebraic equation solvers" (ACM TOMS 31, 2005): fixed-leading-coefficient BDF,
local error test on the weighted RMS norm with weights 1/(rtol |y| + atol).

The integration itself, its start (algebraic values made consistent by Newton, then IDAS
with IDACalcIC) and the compiled integrator (with the on-disk JIT cache) are the solver
layer's one interval integrator (``solver.interval``); this module adds what a transient
needs on top: the outputs on the grid, the algebraic values polished at the output times,
plausibility checks, models without states, and failures that are explained: the message
names the time reached and, from the residual and the Jacobian at the last good point, the
variables and components that dominate.
"""
from __future__ import annotations

import re
import time as _time

import casadi as ca
import numpy as np

from hydrospice.ports.errors import SolverError

from .interval import Z_FAIL, AlgebraicNewton, IntegrationFailure, IntervalIntegrator
# the integrator options and the JIT cache live in solver.sundials; these names stay
# importable from here (benchmarks, tests)
from .sundials import (CACHE_LOG, cache_dir, integrator_key,  # noqa: F401
                       integrator_options as _opts, make_integrator)

__all__ = ["Integrator", "check_values", "CACHE_LOG", "cache_dir", "integrator_key",
           "make_integrator"]


class Integrator:
    """A compiled integrator for one model and one output grid (reused across parameter sets)."""

    def __init__(self, model, grid, settings=None):
        settings = settings or {}
        self.model = model
        self.settings = dict(settings)
        self.grid = np.asarray(grid, dtype=float)
        t0 = _time.perf_counter()
        self.values_map = model.values_fn.map(len(self.grid))
        if len(model.x) == 0:
            # a quasi-static model (no states): algebraic solves at the output times only
            self.F = self.interval = None
            self.solver = "cvodes" if model.is_ode else "idas"
            self.newton = AlgebraicNewton(model) if len(model.z) else None
            self.build_s = _time.perf_counter() - t0
            return
        self.interval = IntervalIntegrator(model, settings, t_grid=self.grid, name="F")
        self.solver = self.interval.solver
        self.F = self.interval.F
        self.newton = self.interval.newton          # the consistent-initialisation routine
        self.build_s = _time.perf_counter() - t0

    def run(self, p=None, x0=None, z0=None):
        """(X, Z, Q, V, wall, stats) on the grid: X unscaled states, Z scaled algebraic
        values (polished), Q quadratures from 0, V all outputs; wall: the SUNDIALS call."""
        m = self.model
        p = m.param_values if p is None else np.asarray(p, dtype=float)
        xs0 = np.array(m.x0(p)).ravel() if x0 is None else np.asarray(x0, float) / m.x_nom
        zg = None
        if not m.is_ode:
            zg = np.array(m.z0(p)).ravel() if z0 is None else np.asarray(z0) / m.z_nom
        if self.interval is None:
            return self._run_static(p, zg, _time.perf_counter())
        try:
            out = self.interval.integrate(float(self.grid[0]), float(self.grid[-1]), xs0, zg, p)
        except IntegrationFailure as f:
            self.messages = f.messages
            raise self._failure(f, p, xs0) from None
        self.messages = self.interval.messages
        wall = self.interval.wall
        one = len(self.grid) == 1
        X = np.array(out["xf"]) if one else np.hstack([xs0[:, None], np.array(out["xf"])])
        nq = m.quad.numel()
        Q = np.hstack([np.zeros((nq, 1)), np.array(out["qf"])]) if nq else \
            np.zeros((0, len(self.grid)))
        if m.is_ode:
            Z = np.zeros((0, len(self.grid)))
        else:
            zf = np.array(out["zf"])
            Z = zf if one else np.hstack([self.interval.z_start[:, None], zf])
            Z = self.polish(p, X, Z)
        V = np.array(self.values_map(self.grid, X, Z, np.repeat(p[:, None], len(self.grid), 1)))
        self.check_values(V)
        return X * m.x_nom[:, None], Z, Q, V, wall, self.interval.stats()

    def _run_static(self, p, z0, t0):
        m = self.model
        N = len(self.grid)
        Z = np.zeros((len(m.z), N))
        if len(m.z):
            z = np.asarray(z0, float)
            for k, t in enumerate(self.grid):
                z, res, _ = self.newton.consistent(float(t), np.zeros(0), z, p)
                if not np.isfinite(res) or res > Z_FAIL:
                    names = [m.flat.table.vars[v].name for v in m.z]
                    raise SolverError(f"{m.flat.circuit.name}: algebraic solve failed at "
                                      f"t = {t:.6g} s (residual {res:.3g}) in "
                                      f"{', '.join(names[:6])}")
                Z[:, k] = z
        X = np.zeros((0, N))
        V = np.array(self.values_map(self.grid, X, Z, np.repeat(p[:, None], N, 1)))
        self.check_values(V)
        nq = m.quad.numel()
        Q = np.zeros((nq, N))
        if nq:
            qf = ca.Function("q", [m.t, m.xs, m.zs, m.p], [m.quad]).map(N)
            qv = np.array(qf(self.grid, X, Z, np.repeat(p[:, None], N, 1)))
            Q = _cumulative_trapezoid(qv, self.grid)
        return X, Z, Q, V, _time.perf_counter() - t0, {"nsteps": 0}

    def check_values(self, V):
        """Refuse non-finite or physically implausible results (nothing is saved)."""
        check_values(self.model, self.grid, V)

    def polish(self, p, X, Z):
        """One Newton solve of the algebraic equations at every output time (vectorised
        over the grid; X: scaled states): IDAS' interpolated algebraic values are only as
        good as its error test, from which they are excluded."""
        return self.newton.polish(self.grid, X, Z, p)

    def _failure(self, f: IntegrationFailure, p, xs0) -> SolverError:
        """The error of a failed run: a start without consistent algebraic values, or the
        integration's explanation."""
        if f.z0 is not None and self.newton is not None:
            t0 = float(self.grid[0])
            par = np.concatenate([xs0, p, [t0]])
            r = self.newton.residual(f.z0, par)
            if not np.isfinite(r) or r > Z_FAIL:
                worst = self.newton.worst(t0, xs0, f.z0, p)
                return SolverError(f"{self.model.flat.circuit.name}: no consistent initial "
                                   f"values of the algebraic unknowns at t = {t0:.6g} s "
                                   f"(residual {r:.3g}); worst: {', '.join(worst)}")
        return self.explain(f.exc, p, xs0, f.z0, f.messages)

    def _state_before(self, t_fail, xs0, z0, p):
        """(x, z, t) a little before ``t_fail``, integrated again without JIT; the start
        when that fails too."""
        m = self.model
        t0 = float(self.grid[0])
        x, z = xs0, (z0 if z0 is not None else np.zeros(len(m.z)))
        if t_fail is None or t_fail <= t0:
            return x, z, t0
        s = dict(self.settings, jit=False, max_num_steps=100000)
        for frac in (1e-6, 1e-4, 1e-2, 1e-1, 0.5):
            tt = t0 + (t_fail - t0) * (1 - frac)
            try:
                X, Z, _ = IntervalIntegrator(m, s, t_grid=[t0, tt], name="F1").run(
                    t0, tt, xs0, z, p)
                return X[:, -1], (Z[:, -1] if Z.size else z), tt
            except SolverError:
                continue
        return x, z, t0

    def explain(self, exc, p, xs0, z0, messages="") -> SolverError:
        """Name when, where and which variables when SUNDIALS gives up.

        The time and step size come from SUNDIALS' own message; the state just before the
        failure is recomputed (integrating to a little before the failure time), and the
        variables are ranked by their scaled rate |dx/dt| / nominal (what blows up) and by the
        diagonal of the Jacobian (what is stiffest), each with its component.
        """
        m = self.model
        text = " ".join(messages.split()) + " " + str(exc)
        tm = re.findall(r"t = ([-+0-9.eE]+)", text)
        hm = re.findall(r"h = ([-+0-9.eE]+)", text)
        code = re.findall(r'returned "([A-Z_]+)"', text)
        t_fail = float(tm[-1]) if tm else None
        h = float(hm[-1]) if hm else None
        names = [m.flat.table.vars[v].name for v in m.x] + [m.flat.table.vars[v].name for v in m.z]
        comps = [m.flat.table.vars[v].component for v in m.x] + \
                [m.flat.table.vars[v].component for v in m.z]
        x, z, t_at = self._state_before(t_fail, xs0, z0, p)
        parts = []
        try:
            f = ca.Function("f", [m.t, m.xs, m.zs, m.p],
                            [ca.vertcat(m.ode, m.alg), ca.jacobian(m.ode, m.xs)])
            r, J = f(t_at, x, z, p)
            r = np.abs(np.array(r).ravel())
            J = np.array(J)
            top = [i for i in np.argsort(-np.nan_to_num(r, nan=np.inf))[:4] if i < len(names)]
            parts.append("fastest-changing: " + ", ".join(
                f"{names[i]} ({'rate' if i < len(m.x) else 'residual'} {r[i]:.3g}, "
                f"component {comps[i]})" for i in top))
            if J.size:
                d = np.abs(np.diag(J))
                stiff = [i for i in np.argsort(-np.nan_to_num(d, nan=np.inf))[:3]]
                parts.append("stiffest: " + ", ".join(f"{names[i]} (1/{1/max(d[i],1e-300):.3g} s)"
                                                      for i in stiff))
            vals = ", ".join(f"{names[i]} = {x[i] * m.x_nom[i]:.4g}" for i in top if i < len(m.x))
            if vals:
                parts.append(f"state at t = {t_at:.6g} s: {vals}")
        except Exception:
            pass
        when = f"at t = {t_fail:.6g} s" if t_fail is not None else "during integration"
        step = f", step size {h:.3g} s" if h is not None else ""
        why = f" ({code[-1]})" if code else ""
        return SolverError(f"{m.flat.circuit.name}: integration failed {when}{step}{why}; "
                           + "; ".join(parts))


def check_values(model, grid, V):
    """Refuse non-finite or physically implausible results (rows of V: the model's
    outputs on ``grid``)."""
    m = model
    bad = ~np.all(np.isfinite(V), axis=1)
    if bad.any():
        rows = np.where(bad)[0]
        k = rows[0]
        t_bad = grid[np.argmax(~np.isfinite(V[k]))]
        raise SolverError(f"{m.flat.circuit.name}: non-finite results from t = {t_bad:.6g} s "
                          f"in {', '.join(m.value_names[i] for i in rows[:8])}")
    table = m.flat.table
    order = sorted(range(len(m.value_names)), key=lambda i: (
        table.index.get(m.value_names[i]) is None or
        table.vars[table.index[m.value_names[i]]].kind != "var", i))
    for i in order:      # component variables before port aliases, for the message
        name = m.value_names[i]
        k = table.index.get(name)
        if k is None or table.vars[k].limits is None:
            continue
        lo, hi = table.vars[k].limits
        out = (V[i] < lo) | (V[i] > hi)
        if out.any():
            j = int(np.argmax(out))
            raise SolverError(
                f"{m.flat.circuit.name}: {name} = {V[i, j]:.4g} {table.vars[k].unit} at "
                f"t = {grid[j]:.6g} s is outside its plausible range [{lo:g}, {hi:g}] "
                f"(component {table.vars[k].component}): is a flow trapped in a closed "
                f"volume, or a relief path missing?")


def _cumulative_trapezoid(y, t):
    """The running trapezoidal integral of the rows of y over t, starting at 0."""
    inc = 0.5 * (y[:, 1:] + y[:, :-1]) * np.diff(t)
    return np.concatenate([np.zeros((y.shape[0], 1)), np.cumsum(inc, axis=1)], axis=1)

