"""Periodic steady state of a rotating machine, revolution by revolution.

A pump or motor at constant speed settles to a periodic solution (of one revolution, or of
one piston pitch for a strictly n_p-symmetric model: ``analysis.rig``) at the latest after a few revolutions (the slowest time constants are those of the port
volumes and lines). ``PeriodicRunner.run`` integrates one period at a time, starting each
from the state at the end of the previous one, and stops when the cycle averages of the
requested outputs change by less than ``tol`` between two successive periods. It reports the
number of periods it took and marks a point that did not converge (``converged = False``):
such a point is never reported silently.

Convergence test. For every output o, ``|mean_k - mean_{k-1}| <= tol * max(|mean_k|,
|mean_{k-1}|, scale_o)``: relative, with an optional absolute floor ``scale_o`` (``scales``)
for a mean that passes through zero (the shaft torque of a motor whose friction eats the
whole theoretical torque at low pressure and part displacement: relative to 0.4 N m the
integration noise alone is above 1e-5). ``analysis.rig.Rig.scales`` sets the floors from the point's
theoretical torque, flow and power, so that the test reads "every efficiency and every loss
fraction changes by less than tol"; without ``scales`` the test is purely relative.

Cycle averages of quadratures (``m.integral`` in components: delivered mass, energy) are
exact differences over the period; other outputs are averaged by the trapezoidal rule on
the output grid. One compiled integrator serves every period and every parameter set: the
solver layer's interval integrator (``solver.interval.IntervalIntegrator``: time mapped onto
the unit interval, t = t_a + tau T, right-hand side times T; t_a and T are two extra
parameters). With ``jit`` it is C-compiled once per model structure and settings on a
machine: ``solver.sundials.make_integrator`` keeps it in an on-disk cache keyed by a hash of
the DAE's expression graph.

Only what the averages and traces need is evaluated: the averaged outputs that are not
quadratures, by a function of those outputs alone (not the model's full output vector).

Restarts (models with algebraic unknowns, IDAS): the interval integrator's restart policy
(``solver.interval``, 4.) with ``calc_ic=False``. Every period starts from algebraic values
made consistent by the solver layer's Newton routine at the start time (residual below
``solver.interval.Z_TOL``), and IDAS then starts without its initial-value correction:
IDACalcIC's line search failed on restarts from perfectly consistent values (residual
4e-13) of the SH7V55-like unit at 25 % displacement and 225 bar, every point of that
pressure. Only a start that Newton cannot make consistent (a cold start far from the
solution) goes through IDACalcIC (a second integrator, compiled when first needed).
Measured on the unit: with and without IDACalcIC the cycle means agree to 1e-7 (the
integration noise at rtol 1e-8) with the same number of steps.
"""
from __future__ import annotations

import difflib
import time as _time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from hydrospice.ports.errors import SolverError
from hydrospice.solver.interval import IntervalIntegrator


def cycle_change(cur: dict, prev: dict, scales: dict | None = None) -> float:
    """The convergence measure of a periodic steady state (the one definition, also the
    calibration's): the largest change of a cycle mean between two successive periods,
    relative to max(|mean|, |previous mean|, ``scales[o]``) - the absolute floor of an output
    whose mean passes through zero (module docstring)."""
    scales = scales or {}
    return max((abs(cur[o] - prev[o]) /
                max(abs(cur[o]), abs(prev[o]), abs(scales.get(o, 0.0)), 1e-300)
                for o in cur), default=0.0)


@dataclass
class PeriodicResult:
    converged: bool
    periods: int
    averages: dict[str, float]
    t: np.ndarray                        # output grid of the last period
    values: dict[str, np.ndarray]        # requested outputs over the last period
    xs_end: np.ndarray                   # scaled state at the end (warm start)
    zs_end: np.ndarray
    t_end: float
    history: list = field(default_factory=list)   # averages per period
    wall: float = 0.0                    # seconds in run()
    steps: int = 0                       # integrator steps, all periods
    settle: float = 0.0                  # fraction of a period integrated before them
    trajectory: tuple | None = None      # (t, X, Z) of the last period: outputs re-evaluated
    #                                      on it for parameters that change no state


class PeriodicRunner:
    """Compiled once per model; ``run`` for any parameter vector and start state."""

    def __init__(self, model, n_per_period=180, settings=None, quad_outputs=()):
        self.model = model
        self.n = int(n_per_period)
        self.tau = np.linspace(0.0, 1.0, self.n + 1)
        s = {"rtol": 1e-6, "atol": 1e-6}
        s.update(settings or {})
        self.settings = s
        # outputs (not quadratures of the model) whose cycle means are integrated by the
        # solver along with the states: exact to the integration tolerance, with the
        # algebraic values of the corrector at every step (the trapezoidal mean on the output
        # grid uses IDAS' interpolated algebraic values, which are outside its error test:
        # on the SH7V55-like unit's shaft torque that is 1e-4 relative noise at part load)
        self.quad_outputs = [o for o in dict.fromkeys(quad_outputs) if o not in model.quad_names]
        for o in self.quad_outputs:
            if o not in model.value_names:
                raise SolverError(f"no output {o!r} to integrate")
        extra = None
        if self.quad_outputs:
            m = model
            v = m.values_fn(m.t, m.xs, m.zs, m.p)
            extra = v[[m.value_names.index(o) for o in self.quad_outputs]]
        self.integ = IntervalIntegrator(model, s, self.tau[1:], extra_quad=extra, calc_ic=False,
                                        name="Fper")
        self._values_map = None
        self._selected = {}               # tuple of value names -> mapped Function

    @property
    def values_map(self):
        """All of the model's outputs on the output grid (``one_period``)."""
        if self._values_map is None:
            self._values_map = self.model.values_fn.map(self.n + 1)
        return self._values_map

    def selected_values(self, names):
        """A mapped function of the named outputs alone (cheap: the full output vector of a
        hydro-mechanical unit has over a thousand entries)."""
        names = tuple(names)
        f = self._selected.get(names)
        if f is None:
            m = self.model
            idx = [m.value_names.index(n) for n in names]
            v = m.values_fn(m.t, m.xs, m.zs, m.p)
            f = ca.Function("vsel", [m.t, m.xs, m.zs, m.p], [v[idx]] if idx else
                            [ca.SX(0, 1)]).map(self.n + 1)
            self._selected[names] = f
        return f

    def _period(self, t_a, T, xs, zs, p, names=None):
        Xr, Zr, Qr = self.integ.run(t_a, t_a + T, xs, zs, p)
        X = np.hstack([xs[:, None], Xr])
        # at the start: the algebraic values the integration started from (consistent with
        # xs), not the first output's
        z0 = self.integ.z_start
        Z = (np.hstack([np.asarray(z0, float).reshape(-1, 1), Zr]) if z0 is not None and
             np.size(z0) == Zr.shape[0] else np.hstack([Zr[:, :1], Zr])) if Zr.size else \
            np.zeros((0, self.n + 1))
        Q = np.hstack([np.zeros((Qr.shape[0], 1)), Qr])
        t = t_a + self.tau * T
        f = self.values_map if names is None else self.selected_values(names)
        V = np.array(f(t, X, Z, np.repeat(p[:, None], self.n + 1, 1)))
        return t, X, Z, Q, V

    def _names(self, outputs, traces):
        """(quadratures, value outputs) of a run: the averaged outputs that are integrated,
        and those averaged on the grid with the traces; unknown names are errors."""
        m = self.model
        qnames = list(m.quad_names) + self.quad_outputs
        for o in outputs:
            if o not in qnames and o not in m.value_names:
                close = difflib.get_close_matches(o, qnames + m.value_names, n=3)
                raise SolverError(f"no output {o!r} to average" +
                                  (f"; did you mean {', '.join(close)}?" if close else ""))
        for o in traces or ():
            if o not in m.value_names:
                raise SolverError(f"no output {o!r} for a trace")
        vnames = list(dict.fromkeys([o for o in outputs if o not in qnames] +
                                    [o for o in (traces or ()) if o in m.value_names]))
        return qnames, vnames

    def one_period(self, t_a, T, xs, zs, p):
        """(t, X, Z, Q, V) of one period with ALL outputs in V (rows: model.value_names)."""
        return self._period(t_a, T, xs, zs, p)

    def run(self, period, outputs, p=None, xs0=None, zs0=None, t0=0.0, tol=1e-5,
            max_periods=60, min_periods=2, scales=None, traces=None,
            settle=0.0) -> PeriodicResult:
        """Periods from (xs0, zs0) until every output's cycle mean changes by less than
        ``tol`` (relative to max(|mean|, scales[o])) between two successive periods.
        ``values`` of the result: the outputs averaged on the grid and ``traces`` (default:
        those), over the last period.

        ``settle``: a fraction of a period (rounded to whole output steps, j / n) integrated
        first and not counted - the fast transient after a warm start from a neighbouring
        operating point (port volumes behind line orifices: tenths of a millisecond) dies in
        it, so the first counted period is already periodic and two periods can converge
        instead of three. The means of a whole period do not depend on its phase; the phase
        the caller sees is kept: ``xs_end``/``t_end`` are the state j output steps before
        the end (at t0 + k T, the phase of a run without settle) and the traces are rotated
        by j steps onto that phase (exact at periodic steady state)."""
        tic = _time.perf_counter()
        m = self.model
        p = m.param_values if p is None else np.asarray(p, float)
        xs = np.array(m.x0(p)).ravel() if xs0 is None else np.asarray(xs0, float)
        zs = (np.array(m.z0(p)).ravel() if zs0 is None else np.asarray(zs0, float)) \
            if not m.is_ode else np.zeros(0)
        qnames, vnames = self._names(outputs, traces)
        scales = dict(scales or {})
        prev = None
        history = []
        t_a = t0
        converged = False
        k = 0
        steps = 0
        j = int(round(float(settle) * self.n)) if settle else 0
        j = min(max(j, 0), self.n - 1)
        dT = j / self.n * period
        if j:
            Xs, Zs, _ = self.integ.run(t_a, t_a + dT, xs, zs, p)
            steps += self.integ.steps()
            xs, zs = Xs[:, -1], (Zs[:, -1] if Zs.size else zs)
            t_a = t_a + dT
        for k in range(1, max_periods + 1):
            t, X, Z, Q, V = self._period(t_a, period, xs, zs, p, vnames)
            steps += self.integ.steps()
            avg = {}
            for o in outputs:
                if o in qnames:
                    i = qnames.index(o)
                    avg[o] = float(Q[i, -1] - Q[i, 0]) / period
                else:
                    avg[o] = float(np.trapezoid(V[vnames.index(o)], t) / period)
            history.append(avg)
            xs, zs = X[:, -1], (Z[:, -1] if Z.size else zs)
            t_a = t_a + period
            if prev is not None and k >= min_periods:
                if cycle_change(avg, prev, scales) < tol:
                    converged = True
                    break
            prev = avg
        vals = {o: V[vnames.index(o)] for o in vnames}
        traj = (t, X, Z)
        if j:
            n = self.n
            xs = X[:, n - j]
            zs = Z[:, n - j] if Z.size else zs
            t_a = t_a - dT
            t = t_a - period + self.tau * period
            vals = {o: np.append(np.roll(v[:-1], j), np.roll(v[:-1], j)[0])
                    for o, v in vals.items()}
        if not m.is_ode and len(m.z):
            zs = self.integ.consistent_z(t_a, xs, zs, p)      # a consistent warm start
        return PeriodicResult(converged, k, history[-1], t, vals, xs, zs, t_a, history,
                              _time.perf_counter() - tic, steps, dT / period, traj)
