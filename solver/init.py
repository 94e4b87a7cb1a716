"""Consistent initial values, with a report of what was fixed and what was solved.

* ``fixed`` (default): every state starts at its start value (a parameter or a number); the
  algebraic unknowns left to the DAE solver are solved by Newton given the states (the solver
  layer's one consistent-initialisation routine, ``solver.interval.AlgebraicNewton``).
* ``steady``: the states are solved too, for d x/dt = 0 and the algebraic equations, except
  *cyclic* states (no equation depends on them, e.g. a shaft angle) which stay fixed.
* When Newton fails from the start values, a homotopy is tried: pseudo-transient
  continuation, i.e. the model itself integrated in time from the start values (the
  simplified problem is the transient, the target the steady state), then Newton again
  from where the transient settled.

Every Newton solve here has the tolerance policy of ``solver.interval.NEWTON`` (iterate to
round-off) and succeeds below the residual ``solver.interval.Z_FAIL``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from hydrospice.ports.errors import SolverError

from .integrate import Integrator
from .interval import Z_FAIL, AlgebraicNewton, Newton


@dataclass
class InitResult:
    xs0: np.ndarray             # scaled states
    zs0: np.ndarray             # scaled algebraic unknowns
    fixed: list[str] = field(default_factory=list)
    solved: list[str] = field(default_factory=list)
    method: str = ""

    def report(self, limit=20) -> str:
        def short(v):
            return ", ".join(v[:limit]) + (f", ... ({len(v)})" if len(v) > limit else "")
        return (f"initialisation ({self.method}): fixed {len(self.fixed)}: {short(self.fixed)}; "
                f"solved {len(self.solved)}: {short(self.solved)}")


def _newton(fun, guess, params):
    """(solution, ok, residual) of fun(u, params) = 0 from ``guess``."""
    sol, r = Newton(fun, "rf_init").solve(guess, params)
    return sol, bool(r < Z_FAIL), r


def initialise(model, p=None, mode="fixed", t0=0.0) -> InitResult:
    m = model
    table = m.flat.table
    p = m.param_values if p is None else np.asarray(p, float)
    xs0 = np.array(m.x0(p)).ravel()
    zs0 = np.array(m.z0(p)).ravel()
    xnames = [table.vars[v].name for v in m.x]
    znames = [table.vars[v].name for v in m.z]
    t = ca.SX(t0)
    if mode == "fixed" and _pinned(m):
        return _initialise_pinned(m, p, xs0, zs0, t0, xnames, znames)
    if mode == "fixed":
        if not len(m.z):
            check_fixed_starts(m, p, xs0, zs0, t0)
            return InitResult(xs0, zs0, xnames, [], "fixed states")
        z, r, _ = AlgebraicNewton(m, "rf_init").consistent(t0, xs0, zs0, p)
        if not r < Z_FAIL:
            raise SolverError(f"{m.flat.circuit.name}: initial algebraic values not found "
                              f"(residual {r:.3g}) for {', '.join(znames[:8])}")
        check_fixed_starts(m, p, xs0, z, t0)
        return InitResult(xs0, z, xnames, znames, "fixed states, Newton on algebraic")
    if mode != "steady":
        raise SolverError(f"unknown init mode {mode!r} (fixed or steady)")
    F = ca.vertcat(m.ode, m.alg)
    J = ca.jacobian(F, m.xs)
    cyclic = [k for k in range(len(m.x)) if J[:, k].nnz() == 0]
    free = [k for k in range(len(m.x)) if k not in cyclic]
    xfree = ca.vertcat(*[m.xs[k] for k in free]) if free else ca.SX(0, 1)
    xcyc = ca.vertcat(*[m.xs[k] for k in cyclic]) if cyclic else ca.SX(0, 1)
    # the cyclic states' own rates are not required to vanish (a shaft keeps turning)
    rows = [k for k in range(len(m.x)) if k not in cyclic] + \
        list(range(len(m.x), len(m.x) + len(m.z)))
    Fr = ca.vertcat(*[F[k] for k in rows]) if rows else ca.SX(0, 1)
    unk = ca.vertcat(xfree, m.zs)
    fun = ca.Function("ss", [unk, ca.vertcat(xcyc, m.p)], [ca.substitute(Fr, m.t, t)])
    guess = np.concatenate([xs0[free], zs0])
    par = np.concatenate([xs0[cyclic], p])
    sol, ok, r = _newton(fun, guess, par)
    method = "steady state by Newton"
    if not ok:
        # homotopy: pseudo-transient continuation from the start values
        xs, zs = xs0.copy(), zs0.copy()
        horizon = 1e-3
        for _ in range(12):
            try:
                integ = Integrator(m, [t0, t0 + horizon], {"rtol": 1e-6, "atol": 1e-8})
                X, Z, _, _, _, _ = integ.run(p, x0=xs * m.x_nom, z0=zs * m.z_nom if len(zs) else None)
                xs = X[:, -1] / m.x_nom
                zs = Z[:, -1] if Z.size else zs
            except SolverError:
                break
            sol, ok, r = _newton(fun, np.concatenate([xs[free], zs]),
                                 np.concatenate([xs[cyclic], p]))
            if ok:
                method = f"steady state by pseudo-transient continuation ({horizon:g} s) + Newton"
                break
            horizon *= 4
        if not ok:
            raise SolverError(f"{m.flat.circuit.name}: no steady state found (residual {r:.3g}); "
                              f"unknowns {', '.join((np.array(xnames)[free]).tolist()[:6])}")
    x = xs0.copy()
    x[free] = sol[:len(free)]
    z = sol[len(free):]
    return InitResult(x, z, [xnames[k] for k in cyclic], [xnames[k] for k in free] + znames,
                      method)


def _pinned(m):
    table = m.flat.table
    return any(table.vars[v].init_free for v in m.x)


def _initialise_pinned(m, p, xs0, zs0, t0, xnames, znames):
    """Initial equations (Modelica's ``initial equation``): a component may ask that some
    variable v keep its start value at t0 (``init_pin``: v(t0) = start, whether v ended up a
    state, an algebraic unknown or an explicit expression) in exchange for leaving states of
    its own free (``init_free``: solved at t0). E.g. a chamber whose mass is the state starts
    at the pressure p0, whatever its volume at the start angle. Newton on [algebraic
    equations; pins] in [z; free states]; the counts must match."""
    table = m.flat.table
    free = [k for k, v in enumerate(m.x) if table.vars[v].init_free]
    idx = {n: i for i, n in enumerate(m.value_names)}
    pins = [k for k, sv in enumerate(table.vars) if sv.init_pin and sv.name in idx]
    if len(pins) != len(free):
        raise SolverError(f"{m.flat.circuit.name}: initial equations: {len(pins)} pinned "
                          f"values ({', '.join(table.vars[k].name for k in pins[:4])}) for "
                          f"{len(free)} free states ({', '.join(xnames[k] for k in free[:4])})")
    t = ca.SX(t0)
    others = [k for k in range(len(m.x)) if k not in free]
    xf = ca.vertcat(*[m.xs[k] for k in free])
    xo = ca.vertcat(*[m.xs[k] for k in others]) if others else ca.SX(0, 1)
    vals = m.values_fn(t, m.xs, m.zs, m.p)
    starts = ca.vertcat(*[ca.SX(table.vars[k].start) for k in pins])
    scale = ca.DM([max(abs(table.vars[k].nominal), 1e-12) for k in pins])
    pin_res = (ca.vertcat(*[vals[idx[table.vars[k].name]] for k in pins]) - starts) / scale
    F = ca.vertcat(ca.substitute(m.alg, m.t, t), pin_res)
    fun = ca.Function("init_pinned", [ca.vertcat(m.zs, xf), ca.vertcat(xo, m.p)], [F])
    guess = np.concatenate([zs0, xs0[free]])
    sol, ok, r = _newton(fun, guess, np.concatenate([xs0[others], p]))
    if not ok:
        raise SolverError(f"{m.flat.circuit.name}: initial values not found (residual "
                          f"{r:.3g}) for {', '.join((znames + [xnames[k] for k in free])[:8])}")
    z = sol[:len(m.z)]
    x = xs0.copy()
    x[free] = sol[len(m.z):]
    return InitResult(x, z, [xnames[k] for k in others],
                      [xnames[k] for k in free] + znames,
                      f"fixed states, {len(pins)} initial equations, Newton")


def check_fixed_starts(model, p, xs0, zs0, t0=0.0, rtol=1e-6):
    """Every variable with a fixed start value must start there. After alias elimination or
    index reduction two fixed starts may be tied by a constraint (two volumes joined
    directly); only one can hold, and the user is told which, instead of one being dropped."""
    m = model
    table = m.flat.table
    psyms = m.p
    vals = np.array(m.values_fn(t0, xs0, zs0, p)).ravel()
    startf = {}
    bad = []
    for i, name in enumerate(m.value_names):
        k = table.index.get(name)
        if k is None:
            continue
        sv = table.vars[k]
        if not sv.fixed or sv.kind != "var" or k not in getattr(table, "declared_states", ()):
            continue
        s = sv.start
        if isinstance(s, ca.SX):
            if s.is_constant():
                s = float(s)
            else:
                f = startf.get(id(s)) or ca.Function("s", [psyms], [s])
                s = float(f(p))
        s = float(s)
        scale = max(abs(s), abs(sv.nominal), 1e-12)
        if abs(vals[i] - s) > rtol * scale + 1e-12:
            bad.append((name, s, vals[i], sv.unit))
    if bad:
        what = "; ".join(f"{n} is fixed at {s:.6g} {u} but starts at {v:.6g}" for n, s, v, u in bad[:4])
        raise SolverError(f"{m.flat.circuit.name}: inconsistent initial values ({what}): the "
                          f"variables are tied by the circuit (e.g. volumes joined directly), "
                          f"so give them the same start or release one (fixed: false)")
