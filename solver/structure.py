"""Structural analysis: alias elimination, matching, Dulmage-Mendelsohn, Pantelides with
dummy derivatives, block-lower-triangular ordering.

The system is a list of scalar residual equations ``f_e(der(x), x, y, p, t) = 0`` over named
scalar variables (``SymbolTable``). A variable whose derivative symbol appears is a
*differential* variable (state candidate); the unknowns of the index-1 problem are the
algebraic variables and the derivatives of the states.

Steps (names from the literature):

1. **Alias elimination** -- equations ``a - b = 0``, ``a + b = 0`` and ``a = 0`` (the
   connection equations, closed ports) are solved by substitution; ``der(b)`` follows
   ``b``. The representative of an alias set prefers component-internal variables, then
   differential ones, so reports speak of ``vol.p``, not ``orf.b.p``.
2. **Matching** -- a maximum bipartite matching equations x unknowns (Hopcroft-Karp,
   networkx). If it is perfect, the DAE is structurally index <= 1.
3. **Dulmage-Mendelsohn** -- if the system is not square or has no perfect matching even
   with each variable merged with its derivatives, the coarse DM decomposition (alternating
   paths from unmatched equations / unknowns) gives the over- and under-determined parts,
   reported with component and variable names; this is a ``StructureError``.
4. **Pantelides (1988)** -- otherwise the system is structurally singular in its highest
   derivatives (high index): the algorithm differentiates the minimally structurally
   singular subsets found by failed augmenting paths (symbolic differentiation of the SX
   equations, exact chain rule), until every equation can be matched to a highest
   derivative.
5. **Dummy derivatives (Mattsson and Soederlind, 1993)** -- from the highest
   differentiation level down, as many derivatives as there are differentiated equations at
   that level are made algebraic ("dummy"), chosen so the Jacobian block is non-singular
   (numerically, at the start point, by column pivoting: the best-conditioned block;
   derivatives of derivatives first, so that states are declared variables with their start
   values, then low-priority variables); the variables whose derivatives stay are the
   states. The result is an index-1 DAE.
6. **BLT** -- Tarjan's strongly connected components of the matched dependency graph, in
   topological order: blocks of size 1 are explicit assignments when the equation is linear
   in its variable; larger blocks are the algebraic loops, named by their equations. Blocks
   that no state derivative depends on are *output-only* (evaluated only at output times).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import networkx as nx
import numpy as np

from hydrospice.ports.errors import StructureError

from .matching import dulmage_mendelsohn, max_matching, short_names, structure_error  # noqa: F401

MAX_DIFF = 6


@dataclass
class Structure:
    table: object
    eqs: list            # SX scalar residuals of the final index-1 system
    eq_names: list[str]
    eq_comp: list[str]
    eq_order: list[int]  # how often each equation was differentiated
    alias: dict          # var index -> (coeff, rep index or None for constants, const)
    states: list[int]
    unknowns: list[int]
    dummies: list[int]
    match: dict          # eq -> var
    blocks: list         # [(eq list, var list)] topological order
    feeds: list[bool]    # block needed by a state derivative
    report: list[str] = field(default_factory=list)
    incidence: list = field(default_factory=list)

    def name(self, v):
        return self.table.vars[v].name

    @property
    def loops(self):
        return [b for b in self.blocks if len(b[0]) > 1]


# ----------------------------------------------------------------------------- helpers
def _vars_in(table, e) -> set[int]:
    out = set()
    for s in ca.symvar(e):
        k = table.index.get(s.name())
        if k is not None:
            out.add(k)
    return out


def _is_numeric_var(table, s):
    return table.index.get(s.name()) is not None


# ----------------------------------------------------------------------------- aliases
def eliminate_aliases(table, exprs, names, kinds):
    """Return (alias map, kept equation indices).

    alias[v] = (c, r, k): variable v = c * var r + k (r None: v = k constant).
    """
    parent: dict[int, tuple[int, float]] = {}   # v -> (root, sign) with v = sign * root

    def find(v):
        sgn = 1.0
        path = []
        while v in parent and parent[v][0] != v:
            path.append(v)
            r, s = parent[v]
            sgn *= s
            v = r
        return v, sgn

    const: dict[int, float] = {}
    dropped = []

    def rank(v):
        sv = table.vars[v]
        return (sv.kind == "var", sv.der is not None, sv.fixed, sv.priority, -v)

    for i, e in enumerate(exprs):
        if kinds[i] == "identity":      # w = der(phi) is not an alias
            continue
        syms = ca.symvar(e)
        if not 1 <= len(syms) <= 2:
            continue
        ks = [table.index.get(s.name()) for s in syms]
        if any(k is None for k in ks) or any(table.vars[k].kind == "der" for k in ks):
            continue
        V = ca.vertcat(*syms)
        J = ca.jacobian(e, V)
        if not J.is_constant():
            continue
        c = [float(J[j]) for j in range(len(syms))]
        c0 = ca.substitute(e, V, ca.DM.zeros(len(syms)))
        if not c0.is_constant():
            continue
        c0 = float(c0)
        if len(syms) == 2:
            if abs(abs(c[0]) - 1) > 0 or abs(abs(c[1]) - 1) > 0 or c0 != 0:
                continue
            a, b = ks
            (ra, sa), (rb, sb) = find(a), find(b)
            if ra == rb:
                continue      # a cycle: keep the equation (redundant -> DM reports it)
            if ra in const or rb in const:
                continue
            # c0 a + c1 b = 0  ->  b = -(c0/c1) a ; in roots: sb rb = -(c0/c1) sa ra
            s = -(c[0] / c[1]) * sa / sb      # rb = s * ra
            if rank(rb) > rank(ra):
                parent[ra] = (rb, 1.0 / s)
                parent.setdefault(rb, (rb, 1.0))
            else:
                parent[rb] = (ra, s)
                parent.setdefault(ra, (ra, 1.0))
            dropped.append(i)
        else:
            if kinds[i] != "connection":
                continue      # v = const from a component stays an equation (DM names it)
            (k,) = ks
            r, s = find(k)
            if r in const or c[0] == 0:
                continue
            const[r] = -c0 / c[0] / s        # k = -c0/c ; root = k / s
            parent.setdefault(r, (r, 1.0))
            dropped.append(i)
    alias = {}
    for v in list(parent):
        r, s = find(v)
        if r in const:
            alias[v] = (0.0, None, s * const[r])
        elif r != v:
            alias[v] = (s, r, 0.0)
    kept = [i for i in range(len(exprs)) if i not in set(dropped)]
    return alias, kept


def apply_aliases(table, alias, exprs):
    """Substitute aliases, and every derivative order of the aliased variables (der(v),
    der(der(v)), ...), into ``exprs``."""
    if not alias:
        return exprs
    frm, to = [], []
    for v, (c, r, k) in alias.items():
        sv = table.vars[v]
        frm.append(sv.sym)
        to.append(ca.SX(k) if r is None else c * table.vars[r].sym)
        d, rd = sv.der, r
        while d is not None:
            frm.append(table.vars[d].sym)
            if rd is None:
                to.append(ca.SX(0))
            else:
                rd = table.der_index(rd)
                to.append(c * table.vars[rd].sym)
            d = table.vars[d].der
    E = ca.substitute(ca.vertcat(*exprs), ca.vertcat(*frm), ca.vertcat(*to))
    return [E[i] for i in range(E.numel())]


def carry_start_values(table, alias) -> list[str]:
    """Move the netlist's start values (``start:``) from aliased variables to the variable that
    represents their class, so that a start given on any member holds (as in Modelica, an
    explicit start on a connected variable is not lost to the connection). v = c r + k gives
    r the start (s_v - k) / c, fixed if v's was. A netlist start beats a component's default
    start; two netlist starts on one class must agree (else a StructureError naming both).
    Returns report lines."""
    lines = []
    owner = {r: r for r in {a[1] for a in alias.values()} if r is not None
             and table.vars[r].user_start}     # root -> the variable its start came from
    for v in sorted(alias):
        c, r, k = alias[v]
        sv = table.vars[v]
        if not sv.user_start or r is None:
            continue
        rv = table.vars[r]
        val = (sv.start - k) / c
        if r in owner:
            try:
                a, b = float(val), float(rv.start)
                clash = abs(a - b) > 1e-12 * max(abs(a), abs(b), 1.0)
            except (TypeError, RuntimeError):  # parameter expressions: not compared
                clash = False
            if clash:
                src = table.vars[owner[r]]
                raise StructureError(
                    f"conflicting start values on one connected variable: {sv.name} = "
                    f"{float(sv.start):g} and {src.name} = {float(src.start):g} ({rv.unit}); "
                    "give one of them", component=sv.component)
        else:
            rv.start, rv.user_start = val, True
            owner[r] = v
            lines.append(f"start of {sv.name} carried to {rv.name}")
        rv.fixed = rv.fixed or sv.fixed
    return lines


# ----------------------------------------------------------------------------- main
def analyse(table, exprs, names, comps, kinds, param_values=None) -> Structure:
    report = []
    alias, kept = eliminate_aliases(table, exprs, names, kinds)
    report.extend(carry_start_values(table, alias))
    n_alias = len(exprs) - len(kept)
    eqs = apply_aliases(table, alias, [exprs[i] for i in kept])
    names = [names[i] for i in kept]
    comps = [comps[i] for i in kept]
    report.append(f"alias elimination removed {n_alias} trivial equations "
                  f"({len(alias)} variables)")
    inc = [_vars_in(table, e) for e in eqs]
    active = _active(table, inc)
    # variables nobody determines
    loose = [k for k, sv in enumerate(table.vars)
             if k not in active and k not in alias and sv.kind != "der"
             and not (sv.der is not None and sv.der in active)]

    def der_of(v):
        d = table.vars[v].der
        return d if (d is not None and d in active) else None

    _check_regular(table, names, comps, inc, active, loose)
    order, base_of, n_diff = _pantelides(table, eqs, names, comps, inc, active, der_of, report)

    # --- dummy derivatives
    dummies = set()
    if n_diff:
        dummies = _dummy_derivatives(table, eqs, order, base_of, inc, active, der_of,
                                     param_values)
        report.append("dummy derivatives (now algebraic): "
                      + short_names(table.vars[v].name for v in sorted(dummies)))
    # a state is a variable whose derivative appears and is not a dummy derivative (the
    # variable itself need not appear undifferentiated)
    states = sorted({table.vars[d].der_of for d in active
                     if table.vars[d].der_of is not None and d not in dummies})
    unknowns = sorted(v for v in active if v not in set(states))
    if len(unknowns) != len(eqs) or loose:
        raise structure_error(table, names, comps, inc, unknowns + loose,
                              f"{len(eqs)} equations for {len(unknowns) + len(loose)} unknowns: ")
    match = max_matching(len(eqs), unknowns, inc)
    if len(match) != len(eqs):
        raise structure_error(table, names, comps, inc, unknowns)

    blocks, feeds = blt(eqs, inc, match, set(unknowns), {der_of(s) for s in states})
    loops = [b for b in blocks if len(b[0]) > 1]
    report.append(f"{len(eqs)} equations, {len(states)} states, {len(unknowns)} unknowns, "
                  f"{len(blocks)} blocks, {len(loops)} algebraic loops, "
                  f"{sum(1 for f in feeds if not f)} output-only blocks")
    for eqb, vb in loops:
        report.append(f"algebraic loop of {len(eqb)}: equations "
                      f"{short_names(names[e] for e in eqb)} in "
                      f"{short_names(table.vars[v].name for v in vb)}")
    return Structure(table, eqs, names, comps, order, alias, states, unknowns, sorted(dummies),
                     match, blocks, feeds, report, inc)


def _check_regular(table, names, comps, inc, active, loose):
    """Structural regularity with each variable merged with its derivatives: a square
    system with a perfect matching, else the Dulmage-Mendelsohn report."""
    merged_inc = [{_root(table, v) for v in s} for s in inc]
    merged_vars = sorted({_root(table, v) for v in active} | set(loose))
    if len(names) != len(merged_vars) or len(max_matching(len(names), merged_vars, merged_inc)) \
            != len(names):
        raise structure_error(table, names, comps, merged_inc, merged_vars)


def _pantelides(table, eqs, names, comps, inc, active, der_of, report):
    """Pantelides' index reduction: differentiates the equations of every structurally
    singular subset until each equation matches a highest derivative. The derivative
    equations are appended to ``eqs``, ``names``, ``comps`` and ``inc`` (and ``active``
    updated) in place. Returns ``(order, base_of, n_diff)``: how often each equation was
    differentiated, the equation each one is the derivative of, and how many were."""
    def unknown_set():
        return sorted(v for v in active if der_of(v) is None)

    order = [0] * len(eqs)
    base_of: list[int | None] = [None] * len(eqs)    # eq i is the derivative of eq base_of[i]
    unknowns = unknown_set()
    match = max_matching(len(eqs), unknowns, inc)
    n_diff = 0
    if len(match) >= len(eqs):
        return order, base_of, n_diff
    match_ve = {v: e for e, v in match.items()}
    for start in range(len(eqs)):
        if start in match:
            continue
        i = start
        for _ in range(MAX_DIFF + 1):
            colored_e, colored_v = set(), set()
            if _augment(i, inc, der_of, match, match_ve, colored_e, colored_v):
                break
            for v in colored_v:
                table.der_index(v)
            newmap = {}
            for l in sorted(colored_e):
                de = table.der(eqs[l])
                eqs.append(de)
                names.append(f"der({names[l]})")
                comps.append(comps[l])
                order.append(order[l] + 1)
                base_of.append(l)
                inc.append(_vars_in(table, de))
                newmap[l] = len(eqs) - 1
                n_diff += 1
            active.clear()
            active.update(_active(table, inc))
            for v in colored_v:
                dv = table.vars[v].der
                e_old = match_ve.get(v)
                if e_old is not None and e_old in newmap:
                    match[newmap[e_old]] = dv
                    match_ve[dv] = newmap[e_old]
            i = newmap[i]
        else:
            raise structure_error(table, names, comps, inc, unknown_set(),
                                  "index reduction did not terminate: ")
    report.append(f"index reduction (Pantelides): {n_diff} equations differentiated: "
                  + short_names(names[e] for e in range(len(eqs)) if order[e] > 0))
    return order, base_of, n_diff


def _active(table, inc):
    """Variables of the system: those appearing, and the integrals of appearing derivatives."""
    act = set().union(*inc) if inc else set()
    stack = list(act)
    while stack:
        v = stack.pop()
        b = table.vars[v].der_of
        if b is not None and b not in act:
            act.add(b)
            stack.append(b)
    return act


def _augment(i, inc, der_of, match, match_ve, colored_e, colored_v):
    """Pantelides' AUGMENTPATH (iterative DFS). Eligible variables: highest derivatives."""
    colored_e.add(i)
    for v in inc[i]:
        if der_of(v) is None and v not in match_ve:
            match[i] = v
            match_ve[v] = i
            return True
    for v in inc[i]:
        if der_of(v) is None and v not in colored_v:
            colored_v.add(v)
            e2 = match_ve[v]
            if e2 not in colored_e and _augment(e2, inc, der_of, match, match_ve,
                                                colored_e, colored_v):
                match[i] = v
                match_ve[v] = i
                return True
    return False


def _dummy_derivatives(table, eqs, order, base_of, inc, active, der_of, param_values):
    """Mattsson-Soederlind selection, numerically at a perturbed start point."""
    # numeric values for evaluating Jacobians
    rng = np.random.default_rng(0)
    allv = sorted(active)
    syms = ca.vertcat(*[table.vars[v].sym for v in allv])
    psyms = ca.vertcat(*[p.sym for p in table.params]) if table.params else ca.SX(0, 1)
    pvals = np.array([p.value for p in table.params]) if param_values is None else param_values
    x0 = []
    for v in allv:
        s = table.vars[v].start
        try:
            val = float(ca.Function("s", [psyms], [ca.SX(s)])(pvals)) if isinstance(s, ca.SX) \
                else float(s)
        except Exception:
            val = 0.0
        x0.append(val * (1 + 0.1 * rng.standard_normal()) + 0.1 * rng.standard_normal())
    x0 = np.array(x0)
    tval = 0.1234
    highest = [e for e in range(len(eqs)) if e not in set(b for b in base_of if b is not None)]
    g = [e for e in highest]
    z = sorted({v for e in g for v in inc[e] if der_of(v) is None and table.vars[v].der_of
                is not None})
    dummies = set()
    while True:
        h = [e for e in g if order[e] > 0]
        if not h:
            break
        cand = sorted({v for e in h for v in inc[e]} & set(z))
        E = ca.vertcat(*[eqs[e] for e in h])
        Z = ca.vertcat(*[table.vars[v].sym for v in cand])
        J = ca.Function("J", [syms, psyms, table.t], [ca.jacobian(E, Z)])
        M = np.array(J(x0, pvals, tval))
        # FIX (dummy-derivative choice): the former greedy "first column that raises the
        # rank", in index order, took any non-zero pivot. For the Cartesian pendulum swinging
        # about the bottom it kept y, der(y) as states, so x came from x^2 + y^2 = L^2, whose
        # Jacobian 2x vanishes as the bob passes the bottom (IDAS failed at t = T/4); and it
        # kept derivative symbols such as der(m2.x) as states, whose start value is a
        # meaningless 0 instead of the user's v0 (two masses on a rod started at rest
        # whatever v0 said). Now the columns are chosen by
        # Gram-Schmidt with column pivoting (largest remaining component first, i.e. the
        # best-conditioned square block at the start point), class by class in the order of
        # _dummy_preference: derivatives of derivatives first (so that states are the
        # declared variables with their start values), then low priority, then ports.
        keys = [_dummy_preference(table, v) for v in cand]
        chosen = _pivoted_columns(M, keys, len(h))
        if len(chosen) < len(h):
            # numerically singular at the sample point: fall back to a structural choice
            inc_h = [{k for k, v in enumerate(cand) if v in inc[e]} for e in h]
            mm = max_matching(len(h), list(range(len(cand))), inc_h)
            chosen = sorted(mm.values())
        sel = [cand[c] for c in chosen]
        dummies.update(sel)
        g = [base_of[e] for e in h]
        z = [table.vars[v].der_of for v in sel]
    return dummies


def _dummy_preference(table, v):
    """Sort key of a candidate dummy derivative v = der(u); smaller = rather made dummy
    (so that u is not a state): u itself a derivative, then low priority, then port
    variables (connection-set copies) before component variables."""
    u = table.vars[table.vars[v].der_of]
    return (u.kind != "der", table.vars[_root(table, v)].priority, u.kind != "port")


def _pivoted_columns(M, keys, n, rtol=1e-9):
    """Choose up to n columns of M spanning its rows well: within each class of equal key
    (in increasing key order), repeatedly take the column with the largest component
    orthogonal to the columns already chosen (Gram-Schmidt with column pivoting)."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    scale = max(float(np.abs(M).max()) if M.size else 0.0, 1e-300)
    Q = np.zeros((M.shape[0], 0))
    chosen: list[int] = []
    for key in sorted(set(keys)):
        cls = [c for c in range(M.shape[1]) if keys[c] == key]
        while len(chosen) < n and cls:
            R = M[:, cls] - Q @ (Q.T @ M[:, cls])
            R = R - Q @ (Q.T @ R)                       # re-orthogonalise (twice is enough)
            norms = np.linalg.norm(R, axis=0)
            k = int(np.argmax(norms))
            if norms[k] <= rtol * scale:
                break
            Q = np.hstack([Q, R[:, k:k + 1] / norms[k]])
            chosen.append(cls.pop(k))
        if len(chosen) == n:
            break
    return chosen


def _root(table, v):
    while table.vars[v].der_of is not None:
        v = table.vars[v].der_of
    return v


def blt(eqs, inc, match, unknown_set, state_ders):
    """Tarjan SCCs of the matched dependency graph in topological order."""
    var_eq = {v: e for e, v in match.items()}
    D = nx.DiGraph()
    D.add_nodes_from(range(len(eqs)))
    for e in range(len(eqs)):
        for v in inc[e]:
            if v in unknown_set and v != match[e]:
                D.add_edge(var_eq[v], e)       # e needs v, solved by var_eq[v]
    C = nx.condensation(D)
    order = list(nx.topological_sort(C))
    blocks = []
    pos = {}
    for k, c in enumerate(order):
        members = sorted(C.nodes[c]["members"])
        blocks.append((members, [match[e] for e in members]))
        pos[c] = k
    need = set()
    for k, (eb, vb) in enumerate(blocks):
        if any(v in state_ders for v in vb):
            need.add(order[k])
    for c in list(need):
        need |= nx.ancestors(C, c)
    feeds = [order[k] in need for k in range(len(blocks))]
    return blocks, feeds
