"""Events by step-and-check with root location and restart.

CasADi's SUNDIALS interfaces (3.6-3.8) do not expose CVODES/IDAS root finding, so events are
handled as PyBaMM's "safe" mode does: integrate one output interval, evaluate the event
functions g(t, x, z, p) at both ends, and where one changes sign in its declared direction,
locate the crossing by the Illinois variant of regula falsi (each trial is a re-integration from
the start of the interval), apply the event's updates to discrete variables and its state
re-initialisations, and restart BDF from the event time.

One compiled integrator serves every interval: the solver layer's interval integrator
(``solver.interval.IntervalIntegrator``: time mapped onto tau in [0, 1], t = t_a + tau dt,
t_a and dt two extra parameters; every restart - after an event too - from algebraic
values made consistent by Newton, then IDACalcIC). Smooth regularisations stay the library
default; events are for what must be discontinuous (hysteresis, stops with restitution,
check-valve seats with latching).

Chattering is diagnosed, not endured: more than ``max_events_per_interval`` events within one
output interval stops the run with the event's name and time.
"""
from __future__ import annotations

import time as _time

import numpy as np

from hydrospice.ports.errors import SolverError

from .interval import IntervalIntegrator

__all__ = ["IntervalIntegrator", "run_with_events"]     # the interval integrator: solver.interval


def _crossed(g0, g1, direction):
    if direction > 0:
        return g0 < 0 <= g1
    if direction < 0:
        return g0 > 0 >= g1
    return (g0 < 0 <= g1) or (g0 > 0 >= g1)


def _locate(integ, m, g, ta, xs, zs, p, g_a, i_ev, hi, f_hi, end, ttol):
    """The earliest crossing in (ta, hi] by the Illinois variant of regula falsi on the
    event ``i_ev`` (each trial integrates again from ta); (t_event, event, state at it)."""
    lo, f_lo = ta, g_a[i_ev]
    side = 0
    for _ in range(60):
        if hi - lo <= ttol:
            break
        tm = hi - f_hi * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
        if not (lo < tm < hi):
            tm = 0.5 * (lo + hi)
        x_m, z_m, q_m = integ.step(ta, tm, xs, zs, p)
        g_m = g(tm, x_m, z_m, p)
        earlier = [i for i, e in enumerate(m.events) if _crossed(g_a[i], g_m[i], e.direction)]
        if earlier:
            hi, f_hi, end = tm, g_m[earlier[0]], (x_m, z_m, q_m)
            if earlier[0] != i_ev:
                i_ev, f_lo = earlier[0], g_a[earlier[0]]
            if side == -1:
                f_lo *= 0.5
            side = -1
        else:
            lo, f_lo = tm, g_m[i_ev]
            if side == 1:
                f_hi *= 0.5
            side = 1
    return hi, i_ev, end


def run_with_events(model, grid, settings, p, xs0, zs0, max_events_per_interval=50,
                    ttol=None):
    """Integrate over ``grid`` from (xs0, zs0) with the model's events; (X, Z, Q, P, log,
    wall): states, algebraic values, quadratures and parameters (discrete variables) at the
    grid, the events as (time, name)."""
    m = model
    integ = IntervalIntegrator(m, settings)
    ttol = ttol or 1e-10 * max(1.0, abs(grid[-1] - grid[0]))
    nq = m.quad.numel()
    X = np.zeros((len(m.x), len(grid)))
    Z = np.zeros((len(m.z), len(grid)))
    Q = np.zeros((nq, len(grid)))
    Pk = np.zeros((len(p), len(grid)))
    xs, zs, p = np.asarray(xs0, float), np.asarray(zs0, float), np.asarray(p, float).copy()
    X[:, 0], Z[:, 0], Pk[:, 0] = xs, zs, p
    q_acc = np.zeros(nq)
    log = []
    t0 = _time.perf_counter()

    def g(t, xs_, zs_, p_):
        return np.array(m.event_fn(t, xs_, zs_, p_)).ravel()

    for k in range(len(grid) - 1):
        ta, tb = float(grid[k]), float(grid[k + 1])
        fired = 0
        while True:
            g_a = g(ta, xs, zs, p)
            xs_b, zs_b, q_b = integ.step(ta, tb, xs, zs, p)
            g_b = g(tb, xs_b, zs_b, p)
            hits = [i for i, e in enumerate(m.events) if _crossed(g_a[i], g_b[i], e.direction)]
            if not hits:
                xs, zs, q_acc = xs_b, zs_b, q_acc + q_b
                break
            te, i_ev, (x_hi, z_hi, q_hi) = _locate(integ, m, g, ta, xs, zs, p, g_a, hits[0],
                                                   tb, g_b[hits[0]], (xs_b, zs_b, q_b), ttol)
            newp, newx = m.event_updates[i_ev](te, x_hi, z_hi, p)
            p = np.array(newp).ravel()
            xs = np.array(newx).ravel()
            zs = z_hi
            q_acc = q_acc + q_hi
            log.append((te, m.events[i_ev].name))
            fired += 1
            if fired > max_events_per_interval:
                raise SolverError(f"{m.flat.circuit.name}: chattering: event "
                                  f"{m.events[i_ev].name} fired {fired} times between "
                                  f"t = {grid[k]:.6g} and {grid[k + 1]:.6g} s (component "
                                  f"{m.events[i_ev].component}); add hysteresis or damping")
            ta = te
            if tb - ta <= ttol:
                break
        X[:, k + 1], Z[:, k + 1], Q[:, k + 1], Pk[:, k + 1] = xs, zs, q_acc, p
    wall = _time.perf_counter() - t0
    return X, Z, Q, Pk, log, wall
