"""Events by step-and-check with root location and restart.

CasADi's SUNDIALS interfaces (3.6-3.8) do not expose CVODES/IDAS root finding, so events are
handled as PyBaMM's "safe" mode does: integrate one output interval, evaluate the event
functions g(t, x, z, p) at both ends, and where one changes sign in its declared direction,
locate the crossing by the Illinois variant of regula falsi (each trial is a re-integration from
the start of the interval), apply the event's updates to discrete variables and its state
re-initialisations, and restart BDF from the event time.

One compiled integrator serves every interval: time is mapped to tau in [0, 1],
t = t_a + tau * dt, and the right-hand side is multiplied by dt; t_a and dt are two extra
parameters. Smooth regularisations stay the library default; events are for what must be
discontinuous (hysteresis, stops with restitution, check-valve seats with latching).

Chattering is diagnosed, not endured: more than ``max_events_per_interval`` events within one
output interval stops the run with the event's name and time.
"""
from __future__ import annotations

import time as _time

import casadi as ca
import numpy as np

from hydrospice.ports.errors import SolverError
from .integrate import _opts, capture_stderr, make_integrator


def interval_dae(m, quad=None):
    """The model's DAE on tau in [0, 1] for an interval [t_a, t_a + dt]: t = t_a + tau dt,
    right-hand sides (ode, quadratures) times dt, the algebraic equations at t; t_a and dt
    are two parameters after the model's. ``quad`` replaces the model's quadratures.
    Returns (dae dict, "cvodes" or "idas")."""
    quad = m.quad if quad is None else quad
    ta, dt = ca.SX.sym("t_a"), ca.SX.sym("dt")
    tau = ca.SX.sym("tau")
    tt = ta + tau * dt

    def sub(e):
        return ca.substitute(e, m.t, tt) * dt

    dae = {"x": m.xs, "p": ca.vertcat(m.p, ta, dt), "t": tau, "ode": sub(m.ode)}
    if quad.numel():
        dae["quad"] = sub(quad)
    if not m.is_ode:
        dae["z"] = m.zs
        dae["alg"] = ca.substitute(m.alg, m.t, tt)
    return dae, ("cvodes" if m.is_ode else "idas")


def call_interval(F, m, ta, tb, args, n, n_quad):
    """Call an interval integrator (``interval_dae``) with ``args``; (X, Z, Q) with one
    column per output point (n of them); a failure becomes a SolverError naming the
    interval."""
    with capture_stderr():
        try:
            r = F(**args)
        except RuntimeError as exc:
            raise SolverError(f"{m.flat.circuit.name}: integration failed between "
                              f"t = {ta:.6g} and {tb:.6g} s ({str(exc).splitlines()[-1]})") \
                from None
    X = np.array(r["xf"]).reshape(-1, n)
    Z = np.array(r["zf"]).reshape(-1, n) if not m.is_ode else np.zeros((0, n))
    Q = np.array(r["qf"]).reshape(-1, n) if n_quad else np.zeros((0, n))
    return X, Z, Q


class IntervalIntegrator:
    """One compiled integrator for any interval [t_a, t_a + dt]: time is mapped onto
    tau in [0, 1] (t = t_a + tau dt, right-hand side times dt; t_a and dt are two extra
    parameters). ``tau_grid`` are the output points inside the interval (default: its end).
    Used for events (intervals of any length) and periodic steady state (one period)."""

    def __init__(self, model, settings, tau_grid=(1.0,)):
        m = self.model = model
        dae, self.solver = interval_dae(m)
        opts = _opts(settings, None, dae=not m.is_ode)
        self.tau_grid = list(map(float, tau_grid))
        self.F = make_integrator("Fint", self.solver, dae, 0.0, self.tau_grid, opts)

    def run(self, ta, tb, xs, zs, p):
        """Integrate from ta to tb; returns (X, Z, Q) at the tau grid (columns)."""
        args = {"x0": xs, "p": np.concatenate([p, [ta, tb - ta]])}
        if not self.model.is_ode:
            args["z0"] = zs
        return call_interval(self.F, self.model, ta, tb, args, len(self.tau_grid),
                             int(self.model.quad.numel()))

    def step(self, ta, tb, xs, zs, p):
        """Integrate from ta to tb; the state, algebraic values and quadratures at tb."""
        X, Z, Q = self.run(ta, tb, xs, zs, p)
        return X[:, -1], (Z[:, -1] if Z.size else zs), Q[:, -1]


def _crossed(g0, g1, direction):
    if direction > 0:
        return g0 < 0 <= g1
    if direction < 0:
        return g0 > 0 >= g1
    return (g0 < 0 <= g1) or (g0 > 0 >= g1)


def run_with_events(model, grid, settings, p, xs0, zs0, max_events_per_interval=50,
                    ttol=None):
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
            # locate the earliest crossing: Illinois on the first event that crossed
            lo, hi, glo, ghi = ta, tb, g_a.copy(), g_b.copy()
            i_ev = hits[0]
            f_lo, f_hi = glo[i_ev], ghi[i_ev]
            side = 0
            x_hi, z_hi, q_hi = xs_b, zs_b, q_b
            for _ in range(60):
                if hi - lo <= ttol:
                    break
                tm = hi - f_hi * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
                if not (lo < tm < hi):
                    tm = 0.5 * (lo + hi)
                x_m, z_m, q_m = integ.step(ta, tm, xs, zs, p)
                g_m = g(tm, x_m, z_m, p)
                earlier = [i for i, e in enumerate(m.events) if _crossed(g_a[i], g_m[i],
                                                                          e.direction)]
                if earlier:
                    hi, f_hi, x_hi, z_hi, q_hi = tm, g_m[earlier[0]], x_m, z_m, q_m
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
            te = hi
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
