"""From a Circuit to a flat system of named scalar equations, and its networkx graph.

``flatten(circuit)``:

1. binds every component (media first) into one ``SymbolTable`` and collects its equations;
2. forms the connection sets (a port listed in several connections joins them) and checks
   them: domains compatible, widths equal, frames equal, one output per signal set;
3. writes the connection equations with Modelica's semantics: across variables equal,
   through variables summing to zero, each domain identity (``w = der(phi)``) once per set;
4. closes declared-closed and optional ports (through = 0), rejects dangling ports.

The graph has a node per component (``comp:NAME``), per port (``port:NAME.PORT``) and per
connection set (``node:K``); ``to_dot`` and ``nx.write_graphml`` draw it.
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass, field

import networkx as nx

from hydrospice.components import Builder, SymbolTable
from hydrospice.components.base import Medium
from hydrospice.library.fluid import ConstantOil
from hydrospice.ports.domains import compatible
from hydrospice.ports.errors import HydrospiceError, NetlistError

from .circuit import Circuit, ComponentSpec, Mark


@dataclass
class FlatSystem:
    circuit: Circuit
    table: SymbolTable
    builder: Builder
    graph: nx.Graph
    sets: list[list[tuple[str, str]]] = field(default_factory=list)

    @property
    def equations(self):
        return self.builder.equations

    @property
    def outputs(self):
        return self.builder.outputs

    @property
    def integrals(self):
        return self.builder.integrals


def _resolve(circuit: Circuit, ref: str, mark: Mark):
    if not isinstance(ref, str) or "." not in ref:
        raise mark.error(NetlistError, f"port reference {ref!r} must look like 'component.port'")
    comp, port = ref.rsplit(".", 1)
    spec = circuit.components.get(comp)
    if spec is None:
        close = difflib.get_close_matches(comp, circuit.components.keys(), n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        raise mark.error(NetlistError, f"connection to unknown component {comp!r}{hint}")
    if port not in spec.instance.ports():
        known = ", ".join(spec.instance.ports()) or "none"
        raise mark.error(NetlistError, f"{spec.instance.type_name} has no port {port!r} "
                         f"(ports: {known})", component=comp)
    return comp, port


def flatten(circuit: Circuit) -> FlatSystem:
    table = SymbolTable()
    b = Builder(table)
    _bind_components(circuit, table, b)
    groups, marks, closed = _connection_sets(circuit)
    G = _circuit_graph(circuit)
    sets = []
    for k, members in enumerate(sorted(groups.values())):
        mark = marks[members[0]]
        views = [(r, circuit.components[r[0]].instance.port_views[r[1]]) for r in members]
        _check_set(views, mark)
        G.add_node(f"node:{k}", kind="node", domain=views[0][1].domain.name)
        for r, _ in views:
            G.add_edge(f"port:{r[0]}.{r[1]}", f"node:{k}")
        sets.append(members)
        b.component = f"node{k}"
        _connection_equations(b, views, k)
    _close_unconnected(circuit, b, marks.keys(), closed)
    # variables the components differentiate: their fixed starts are initial conditions
    table.declared_states = {k for k, v in enumerate(table.vars) if v.der is not None}
    return FlatSystem(circuit, table, b, G, sets)


def _bind_components(circuit: Circuit, table: SymbolTable, b: Builder):
    """Bind the media, then every other component, and collect its equations in ``b``."""
    media = {n: s.instance for n, s in circuit.components.items() if isinstance(s.instance, Medium)}
    if "fluid" not in media and any(s.instance.fluid_name == "fluid"
                                   for s in circuit.components.values()
                                   if not isinstance(s.instance, Medium)):
        # the default medium, as Amesim's FP00
        circuit.components["fluid"] = ComponentSpec("fluid", ConstantOil("fluid"))
        media["fluid"] = circuit.components["fluid"].instance
    for name, m in media.items():
        m.bind(table)
    for name, spec in circuit.components.items():
        inst = spec.instance
        if isinstance(inst, Medium):
            continue
        fluid = media.get(inst.fluid_name)
        if fluid is None and inst.fluid_name != "fluid":
            raise spec.mark.error(NetlistError, f"unknown fluid {inst.fluid_name!r} "
                                  f"(media: {', '.join(media) or 'none'})", component=name)
        try:
            inst.bind(table, fluid)
            b.component = name
            inst.equations(b)
        except HydrospiceError as e:
            raise spec.mark.error(type(e), e.message, component=e.component or name,
                                  item=e.item) from None


def _connection_sets(circuit: Circuit):
    """The connection sets (a port listed in several connections joins them), by root port:
    ``(groups, marks, closed)`` with ``marks`` the first connection's mark of every connected
    port and ``closed`` the ports declared closed."""
    parent: dict[tuple, tuple] = {}

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    marks: dict[tuple, Mark] = {}
    for conn in circuit.connections:
        if len(conn.ports) < 2:
            raise conn.mark.error(NetlistError, "a connection needs at least two ports")
        refs = [_resolve(circuit, r, conn.mark) for r in conn.ports]
        for r in refs:
            parent.setdefault(r, r)
            marks.setdefault(r, conn.mark)
        for r in refs[1:]:
            ra, rb = find(refs[0]), find(r)
            if ra != rb:
                parent[rb] = ra
    closed = {}
    for ref, mark in circuit.closed.items():
        r = _resolve(circuit, ref, mark)
        if r in parent:
            raise mark.error(NetlistError, f"port {ref} is declared closed but is connected")
        closed[r] = mark
    groups: dict[tuple, list] = {}
    for r in parent:
        groups.setdefault(find(r), []).append(r)
    return groups, marks, closed


def _circuit_graph(circuit: Circuit) -> nx.Graph:
    """The graph's component and port nodes (the connection-set nodes are added later)."""
    G = nx.Graph()
    for name, spec in circuit.components.items():
        G.add_node(f"comp:{name}", kind="component", type=spec.instance.type_name)
        for pname, port in spec.instance.ports().items():
            view = spec.instance.port_views[pname]
            G.add_node(f"port:{name}.{pname}", kind="port", domain=port.domain.name,
                       width=view.width, frame=port.frame or "")
            G.add_edge(f"comp:{name}", f"port:{name}.{pname}")
    return G


def _close_unconnected(circuit: Circuit, b: Builder, connected, closed):
    """Close the ports in no connection set: declared-closed and optional ones (through =
    0, signal inputs at their default); any other one is an error."""
    for name, spec in circuit.components.items():
        inst = spec.instance
        for pname, port in inst.ports().items():
            r = (name, pname)
            if r in connected:
                continue
            view = inst.port_views[pname]
            if r not in closed and not port.optional:
                if port.domain.name == "signal_in" and port.default is not None:
                    pass
                else:
                    raise spec.mark.error(
                        NetlistError, f"port {pname!r} ({port.domain.name}) is not connected; "
                        f"connect it or list '{name}.{pname}' under closed:", component=name)
            b.component = f"{name}.{pname}"
            _close_port(b, view, port, spec.mark, name, pname)


def _check_set(views, mark):
    (r0, v0) = views[0]
    for r, v in views[1:]:
        where = f"{r0[0]}.{r0[1]} and {r[0]}.{r[1]}"
        if not compatible(v0.domain, v.domain):
            raise mark.error(NetlistError, f"cannot connect {where}: domains "
                             f"{v0.domain.name} and {v.domain.name} differ")
        if v0.width != v.width:
            raise mark.error(NetlistError, f"cannot connect {where}: widths {v0.width} and "
                             f"{v.width} differ (use a manifold component to fan in)")
        if (v0.decl.frame or None) != (v.decl.frame or None):
            raise mark.error(NetlistError, f"cannot connect {where}: frames "
                             f"{v0.decl.frame} and {v.decl.frame} differ")
    if v0.domain.name.startswith("signal"):
        outs = [r for r, v in views if v.domain.name == "signal_out"]
        if len(outs) != 1:
            names = ", ".join(f"{r[0]}.{r[1]}" for r, _ in views)
            raise mark.error(NetlistError, f"signal connection [{names}] needs exactly one "
                             f"output, has {len(outs)}")


def _connection_equations(b: Builder, views, k):
    dom = views[0][1].domain
    if dom.name.startswith("signal"):
        out = next(v for r, v in views if v.domain.name == "signal_out")
        for r, v in views:
            if v is not out:
                b.eq(v.u, out.u, f"u_{r[0]}.{r[1]}", kind="connection")
        return
    first = views[0][1]
    for pv in dom.variables:
        if pv.kind == "across":
            for r, v in views[1:]:
                b.eq(v.vars[pv.name], first.vars[pv.name], f"{pv.name}_{r[0]}.{r[1]}",
                     kind="connection")
        elif pv.kind == "through":
            total = sum((v.vars[pv.name] for _, v in views[1:]), first.vars[pv.name])
            b.eq(total, 0, f"sum_{pv.name}", kind="connection")
    for lhs, rhs in dom.identities:
        b.eq(first.vars[lhs], b.der(first.vars[rhs]), f"{lhs}=der({rhs})", kind="identity")


def _close_port(b: Builder, view, port, mark, name, pname):
    dom = view.domain
    if dom.name == "signal_in":
        if port.default is None:
            raise mark.error(NetlistError, f"signal input {pname!r} is not connected and has "
                             "no default", component=name)
        b.eq(view.u, port.default, "default", kind="connection")
        return
    if dom.name == "signal_out":
        return
    for pv in dom.through:
        b.eq(view.vars[pv.name], 0, f"closed_{pv.name}", kind="connection")
    for lhs, rhs in dom.identities:
        b.eq(view.vars[lhs], b.der(view.vars[rhs]), f"{lhs}=der({rhs})", kind="identity")


def to_dot(G: nx.Graph) -> str:
    """Graphviz DOT text of the circuit graph (components as boxes, nodes as dots)."""
    lines = ["graph circuit {", "  rankdir=LR;"]
    for n, d in G.nodes(data=True):
        label = n.split(":", 1)[1]
        if d["kind"] == "component":
            lines.append(f'  "{n}" [shape=box, label="{label}\\n{d["type"]}"];')
        elif d["kind"] == "port":
            w = f"[{d['width']}]" if d["width"] != 1 else ""
            lines.append(f'  "{n}" [shape=ellipse, fontsize=9, label="{label.split(".")[-1]}{w}"];')
        else:
            lines.append(f'  "{n}" [shape=point, xlabel="{d["domain"]}"];')
    for a, c in G.edges():
        lines.append(f'  "{a}" -- "{c}";')
    lines.append("}")
    return "\n".join(lines)
