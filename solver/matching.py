"""Bipartite matching, the coarse Dulmage-Mendelsohn split and the structural error report
of ``solver.structure``: which equations are surplus, which unknowns free, and which
components are short of equations, in component and variable names."""
from __future__ import annotations

import networkx as nx

from hydrospice.ports.errors import StructureError


def short_names(names, limit=12):
    """``a, b, c`` -- at most ``limit`` names, then how many there are in all."""
    names = list(names)
    if len(names) <= limit:
        return ", ".join(names)
    return ", ".join(names[:limit]) + f", ... ({len(names)} in all)"


def dulmage_mendelsohn(n_eq, var_list, inc, match_ev):
    """Coarse DM split from a maximum matching. Returns (over_eqs, over_vars, under_eqs,
    under_vars) as sets; ``inc[e]`` are the unknowns of equation e."""
    var_set = set(var_list)
    match_ve = {v: e for e, v in match_ev.items()}
    adj_v: dict[int, list[int]] = {v: [] for v in var_list}
    for e in range(n_eq):
        for v in inc[e]:
            if v in var_set:
                adj_v[v].append(e)
    # over-determined: from unmatched equations, e -any-> v -matched-> e'
    over_e, over_v = set(), set()
    stack = [e for e in range(n_eq) if e not in match_ev]
    over_e.update(stack)
    while stack:
        e = stack.pop()
        for v in inc[e]:
            if v in var_set and v not in over_v:
                over_v.add(v)
                e2 = match_ve.get(v)
                if e2 is not None and e2 not in over_e:
                    over_e.add(e2)
                    stack.append(e2)
    under_e, under_v = set(), set()
    stack = [v for v in var_list if v not in match_ve]
    under_v.update(stack)
    while stack:
        v = stack.pop()
        for e in adj_v[v]:
            if e not in under_e:
                under_e.add(e)
                v2 = match_ev.get(e)
                if v2 is not None and v2 not in under_v:
                    under_v.add(v2)
                    stack.append(v2)
    return over_e, over_v, under_e, under_v


def max_matching(n_eq, var_list, inc):
    """Hopcroft-Karp on integer nodes (equation e -> e, variable v -> n_eq + v) with edges
    added in sorted order, so the matching, and hence the assembled model, is the same in
    every process (tuple nodes made it depend on PYTHONHASHSEED)."""
    G = nx.Graph()
    G.add_nodes_from(range(n_eq), bipartite=0)
    G.add_nodes_from((n_eq + v for v in sorted(var_list)), bipartite=1)
    vs = set(var_list)
    for e in range(n_eq):
        for v in sorted(inc[e]):
            if v in vs:
                G.add_edge(e, n_eq + v)
    M = nx.bipartite.hopcroft_karp_matching(G, top_nodes=range(n_eq))
    return {e: M[e] - n_eq for e in range(n_eq) if e in M}


def structure_error(table, names, comps, inc, var_list, title="") -> StructureError:
    n = len(names)
    match = max_matching(n, var_list, inc)
    over_e, over_v, under_e, under_v = dulmage_mendelsohn(n, var_list, inc, match)
    # the components short of equations: own unknowns minus own equations in the
    # under-determined part (connection equations belong to no component)
    deficit: dict[str, int] = {}
    for v in under_v:
        c = table.vars[v].component
        deficit[c] = deficit.get(c, 0) + 1
    for e in under_e:
        deficit[comps[e]] = deficit.get(comps[e], 0) - 1
    short = {c: d for c, d in deficit.items() if d > 0 and c in
             {table.vars[v].component for v in under_v}}
    match = _prefer_free_in(table, inc, var_list, match, set(short))
    free = [v for v in var_list if v not in set(match.values())]
    extra = [e for e in range(n) if e not in match]
    parts = []
    if free:
        parts.append(f"under-determined by {len(free)}: free unknowns "
                     f"{short_names(table.vars[v].name for v in free)}; the under-determined part "
                     f"involves {short_names(sorted(table.vars[v].name for v in under_v))}")
        comps_u = sorted({table.vars[v].component for v in under_v})
        parts[-1] += f" (components {short_names(comps_u)})"
        if short:
            parts[-1] += "; short of equations: " + ", ".join(
                f"{c} by {d}" for c, d in sorted(short.items(), key=lambda kv: -kv[1]))
    if extra:
        parts.append(f"over-determined by {len(extra)}: surplus equations "
                     f"{short_names(names[e] for e in extra)}; the over-determined part "
                     f"involves {short_names(sorted(names[e] for e in over_e))}")
    msg = (title + "; ".join(parts)) if parts else title + "structurally singular"
    err = StructureError(msg)
    err.free = [table.vars[v].name for v in free]
    err.surplus = [names[e] for e in extra]
    err.under_vars = sorted(table.vars[v].name for v in under_v)
    err.over_eqs = sorted(names[e] for e in over_e)
    return err


def _prefer_free_in(table, inc, var_list, match, comps_short):
    """Re-choose the maximum matching so that the unmatched (free) unknowns lie in the
    components short of equations, by flipping alternating paths from each free unknown
    elsewhere to a matched unknown of such a component."""
    if not comps_short:
        return match
    match = dict(match)
    vset = set(var_list)
    adj: dict[int, list[int]] = {v: [] for v in var_list}
    for e, vs in enumerate(inc):
        for v in vs:
            if v in vset:
                adj[v].append(e)
    for _ in range(len(var_list)):
        match_ve = {v: e for e, v in match.items()}
        free = [v for v in var_list if v not in match_ve]
        todo = [u for u in free if table.vars[u].component not in comps_short]
        if not todo:
            break
        moved = False
        for u in todo:
            # BFS u -e-> w (matched to e) ...; stop at w in a short component
            prev = {u: None}
            queue = [u]
            target = None
            while queue and target is None:
                v = queue.pop(0)
                for e in adj[v]:
                    w = match.get(e)
                    if w is None or w in prev:
                        continue
                    prev[w] = (v, e)
                    if table.vars[w].component in comps_short:
                        target = w
                        break
                    queue.append(w)
            if target is None:
                continue
            w = target
            while prev[w] is not None:       # flip: e rematched to v, w becomes free
                v, e = prev[w]
                match[e] = v
                w = v
            moved = True
            break
        if not moved:
            break
    return match
