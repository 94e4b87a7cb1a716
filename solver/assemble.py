"""Assembly: from the BLT-sorted index-1 system to one set of CasADi functions.

Walking the blocks in topological order, a block of one equation that is linear in its
unknown is solved symbolically (``v = -r/c`` with ``r`` the residual at ``v = 0`` and ``c``
its coefficient) and substituted forward; every other block (algebraic loops, nonlinear
scalar equations) keeps its unknowns as algebraic variables ``z`` of the DAE with its
residuals in ``alg``. A state derivative that is solved explicitly gives the ODE right-hand
side directly; one that sits in an implicit block is an algebraic variable with
``der(x) = z``. Explicit blocks that feed no derivative are left out of the DAE and
evaluated only at output times (``Model.values``, vectorised over the output grid with
``Function.map``). Quadratures (``m.integral``) go to SUNDIALS' ``quad``, outside error
control.

States and algebraic variables are scaled by their nominal values (so one absolute tolerance
fits pressures in Pa and gaps in m); parameters stay symbolic (the vector ``p``), so a sweep or
a calibration changes values and never rebuilds.
"""
from __future__ import annotations

import difflib
import time as _time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from hydrospice.ports.errors import ParameterError, StructureError

from .structure import apply_aliases

#: linear algebraic loops up to this size are solved symbolically (larger ones go to IDAS)
MAX_LINEAR_BLOCK = 12


@dataclass
class Model:
    flat: object
    structure: object
    x: list[int]                      # state variable indices
    z: list[int]                      # algebraic (implicit) variable indices
    x_nom: np.ndarray
    z_nom: np.ndarray
    ode: ca.SX                        # d(x/x_nom)/dt in scaled variables
    alg: ca.SX
    quad: ca.SX
    xs: ca.SX                         # scaled state symbols
    zs: ca.SX
    p: ca.SX
    t: ca.SX
    x0: ca.Function                   # p -> scaled x0
    z0: ca.Function                   # p -> scaled z guess
    values_fn: ca.Function            # (t, xs, zs, p) -> all variable values + outputs
    value_names: list[str]
    value_units: list[str]
    quad_names: list[str]
    quad_units: list[str]
    param_names: list[str]
    param_values: np.ndarray
    build_times: dict = field(default_factory=dict)
    explicit_count: int = 0
    events: list = field(default_factory=list)      # builder Event objects
    event_fn: ca.Function | None = None              # (t, xs, zs, p) -> event functions
    event_updates: list = field(default_factory=list)  # per event: Function -> (p, xs)

    @property
    def is_ode(self):
        return len(self.z) == 0

    def param_index(self, name: str) -> int:
        try:
            return self.param_names.index(name)
        except ValueError:
            close = difflib.get_close_matches(name, self.param_names, n=3)
            raise ParameterError(f"no parameter {name!r}" + (f"; did you mean {', '.join(close)}?"
                                                             if close else "")) from None

    def params(self, overrides: dict | None = None) -> np.ndarray:
        p = self.param_values.copy()
        for k, v in (overrides or {}).items():
            p[self.param_index(k)] = float(v)
        return p

    def residual_fn(self):
        """f(t, xs, zs, p) -> [ode; alg] (for diagnosis of failures)."""
        return ca.Function("res", [self.t, self.xs, self.zs, self.p],
                           [ca.vertcat(self.ode, self.alg)])


def _sub(e, solved_syms: dict, solved_exprs: dict):
    deps = [s for s in ca.symvar(e) if s.name() in solved_syms]
    if not deps:
        return e
    return ca.substitute(e, ca.vertcat(*deps), ca.vertcat(*[solved_exprs[s.name()] for s in deps]))


def build_model(flat, structure) -> Model:
    t0 = _time.perf_counter()
    table = structure.table
    P = ca.vertcat(*[p.sym for p in table.params]) if table.params else ca.SX(0, 1)
    pvals = np.array([p.value for p in table.params], dtype=float)
    st = structure
    states = st.states
    x_nom = np.array([abs(table.vars[v].nominal) or 1.0 for v in states])
    # the scaled state symbols replace the state symbols
    xs = ca.SX.sym("xs", len(states))
    solved_syms, solved_exprs, z_vars, zs, alg, explicit = _solve_blocks(table, st, xs, x_nom)
    z_nom = np.array([abs(table.vars[v].nominal) or 1.0 for v in z_vars])
    ode = []
    for k, v in enumerate(states):
        d = table.vars[v].der
        ode.append(solved_exprs[table.vars[d].name] / x_nom[k])
    ode = ca.vertcat(*ode) if ode else ca.SX(0, 1)

    sol_names = list(solved_syms)
    sol_from = ca.vertcat(*[table.vars[solved_syms[n]].sym for n in sol_names])
    sol_to = ca.vertcat(*[solved_exprs[n] for n in sol_names])

    def resolve(e):
        """Any expression in model symbols -> expression of (t, xs, zs, p)."""
        e = ca.vec(ca.SX(e))
        if e.numel() == 0:
            return ca.SX(0, 1)
        e = ca.vertcat(*apply_aliases(table, st.alias, [e[i] for i in range(e.numel())]))
        return ca.substitute(e, sol_from, sol_to)

    names, units, exprs = _value_exprs(flat, table)
    allv = resolve(ca.vertcat(*exprs))
    quad_names, quad_units, quads = _quadrature_exprs(flat)
    quad = resolve(ca.vertcat(*quads)) if quads else ca.SX(0, 1)
    t = table.t
    leftover = [s.name() for s in ca.symvar(ca.vertcat(ode, alg, quad, allv))
                if s.name() in table.index]
    if leftover:
        raise StructureError("internal: unresolved variables after assembly: "
                             + ", ".join(leftover[:10]))
    # common subexpressions (a flow written into two port equations, a density used by
    # several elements) are evaluated once
    ode, alg, quad, allv = (ca.cse(e) if e.numel() else e for e in (ode, alg, quad, allv))
    x0 = [ca.SX(table.vars[v].start) / x_nom[k] for k, v in enumerate(states)]
    z0 = [ca.SX(table.vars[v].start) / z_nom[k] for k, v in enumerate(z_vars)]
    x0f = ca.Function("x0", [P], [ca.vertcat(*x0) if x0 else ca.SX(0, 1)])
    z0f = ca.Function("z0", [P], [ca.vertcat(*z0) if z0 else ca.SX(0, 1)])
    values_fn = ca.Function("values", [t, xs, zs, P], [allv])
    m = Model(flat, st, states, z_vars, x_nom, z_nom, ode, alg, quad, xs, zs, P, t, x0f, z0f,
              values_fn, names, units, quad_names, quad_units,
              [p.name for p in table.params], pvals, explicit_count=explicit)
    if flat.builder.events:
        _add_events(m, flat.builder.events, table, resolve)
    m.build_times["assemble_s"] = _time.perf_counter() - t0
    return m


def _solve_blocks(table, st, xs, x_nom):
    """Walk the BLT blocks: explicit and small linear blocks are solved symbolically, the
    others' unknowns become scaled algebraic variables with their residuals in ``alg``.
    Returns ``(solved_syms, solved_exprs, z_vars, zs, alg, explicit)``: variable name ->
    index and -> expression of (t, xs, zs, p), the algebraic variables, their symbols, the
    residuals and the count of variables solved explicitly."""
    solved_syms: dict[str, int] = {}
    solved_exprs: dict[str, ca.SX] = {}
    for k, v in enumerate(st.states):
        nm = table.vars[v].name
        solved_syms[nm] = v
        solved_exprs[nm] = xs[k] * x_nom[k]
    z_vars: list[int] = []
    z_syms: list[ca.SX] = []
    alg: list[ca.SX] = []
    explicit = 0
    for (eb, vb), feeds in zip(st.blocks, st.feeds):
        if len(eb) == 1:
            e = _sub(st.eqs[eb[0]], solved_syms, solved_exprs)
            v = vb[0]
            vs = table.vars[v].sym
            c = ca.jacobian(e, vs)
            if not ca.depends_on(c, vs):
                r = ca.substitute(e, vs, ca.SX(0))
                solved_syms[table.vars[v].name] = v
                solved_exprs[table.vars[v].name] = -r / c
                explicit += 1
                continue
        if 1 < len(eb) <= MAX_LINEAR_BLOCK:
            # a linear algebraic loop (e.g. two capacities on one node, a rigid mechanism):
            # solved symbolically, so it does not reach the DAE solver
            E = ca.vertcat(*[_sub(st.eqs[e], solved_syms, solved_exprs) for e in eb])
            V = ca.vertcat(*[table.vars[v].sym for v in vb])
            A = ca.jacobian(E, V)
            if not ca.depends_on(A, V):
                r0 = ca.substitute(E, V, ca.DM.zeros(len(vb)))
                sol = ca.solve(A, -r0)
                for k, v in enumerate(vb):
                    solved_syms[table.vars[v].name] = v
                    solved_exprs[table.vars[v].name] = sol[k]
                explicit += len(vb)
                continue
        # implicit block: unknowns become algebraic variables (scaled)
        for v in vb:
            nom = abs(table.vars[v].nominal) or 1.0
            zsym = ca.SX.sym(f"z{len(z_vars)}")
            z_vars.append(v)
            z_syms.append(zsym)
            solved_syms[table.vars[v].name] = v
            solved_exprs[table.vars[v].name] = zsym * nom
        for e in eb:
            r = _sub(st.eqs[e], solved_syms, solved_exprs)
            alg.append(r / max(1.0, _residual_scale(table, st, e)))
    zs = ca.vertcat(*z_syms) if z_syms else ca.SX(0, 1)
    alg = ca.vertcat(*alg) if alg else ca.SX(0, 1)
    return solved_syms, solved_exprs, z_vars, zs, alg, explicit


def _value_exprs(flat, table):
    """Names, units and model-symbol expressions of every variable (aliases included, no
    derivative symbols) and of every element of the declared outputs."""
    names, units, exprs = [], [], []
    for k, sv in enumerate(table.vars):
        if sv.kind == "der":
            continue
        names.append(sv.name)
        units.append(sv.unit)
        exprs.append(sv.sym)
    for o in flat.outputs:
        # named like variables: name[i] for columns, name[i].x for (n, 3), row-major
        rows, cols = o.expr.shape
        enames = table.element_names(o.name, rows, cols) if cols in (1, 3) else \
            [[f"{o.name}[{i},{j}]" for j in range(cols)] for i in range(rows)]
        for i in range(rows):
            for j in range(cols):
                names.append(enames[i][j])
                units.append(o.unit)
                exprs.append(o.expr[i, j])
    return names, units, exprs


def _quadrature_exprs(flat):
    """Names, units and expressions of the quadratures (``m.integral``), one per element."""
    quad_names, quad_units, quads = [], [], []
    for o in flat.integrals:
        n = o.expr.numel()
        for i in range(n):
            quad_names.append(o.name + (f"[{i}]" if n > 1 else ""))
            quad_units.append(o.unit)
            quads.append(ca.vec(o.expr)[i])
    return quad_names, quad_units, quads


def _add_events(m: Model, evs, table, resolve):
    """The event functions and, per event, its update ``(t, xs, zs, p) -> (p, xs)``."""
    t, xs, zs, P = m.t, m.xs, m.zs, m.p
    m.events = evs
    m.event_fn = ca.Function("events", [t, xs, zs, P],
                             [resolve(ca.vertcat(*[e.expr for e in evs]))])
    pnames = {p.name: i for i, p in enumerate(table.params)}
    for e in evs:
        newp = ca.SX(P)
        for sym, expr in e.updates:
            newp[pnames[sym.name()]] = resolve(expr)
        newx = ca.SX(xs)
        for sym, expr in e.reinit:
            k = m.x.index(table.index[sym.name()])
            newx[k] = resolve(expr) / m.x_nom[k]
        m.event_updates.append(ca.Function(f"upd{len(m.event_updates)}", [t, xs, zs, P],
                                            [newp, newx]))


def _residual_scale(table, st, e):
    return 1.0
