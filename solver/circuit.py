"""A flat circuit: component instances and connection sets, ready to be graphed and built.

The YAML loader (``solver.netlist``) produces one; tests and scripts may build one in Python::

    c = Circuit("charge")
    c.add("src", "hydraulic.PressureSource", p="100 bar")
    c.add("orf", "hydraulic.Orifice", A="1 mm^2")
    c.add("vol", "hydraulic.Volume", V="1 L")
    c.connect("src.a", "orf.a")
    c.connect("orf.b", "vol.a")

Names are hierarchical and dotted: a component ``pistons`` inside sub-netlist instance
``unit`` is ``unit.pistons``; its port ``A`` is ``unit.pistons.A``.
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import Any

from hydrospice.components import Component, lookup
from hydrospice.ports.errors import HydrospiceError, NetlistError
from hydrospice.ports.units import parse_quantity


@dataclass
class Mark:
    """Where something was written: file, line, column (1-based)."""
    file: str | None = None
    line: int | None = None
    column: int | None = None

    def error(self, cls, message, **kw):
        return cls(message, file=self.file, line=self.line, column=self.column, **kw)


@dataclass
class ComponentSpec:
    name: str
    instance: Component
    mark: Mark = field(default_factory=Mark)


@dataclass
class Connection:
    ports: list[str]                 # dotted port references "comp.port"
    mark: Mark = field(default_factory=Mark)


#: simulation settings, SI, with defaults; the netlist's ``simulation:`` block overrides
SIMULATION_DEFAULTS: dict[str, Any] = {
    "t_end": 1.0,          # s
    "t_start": 0.0,        # s
    "n_out": 501,          # output points (uniform grid)
    "rtol": 1e-6,
    "atol": 1e-6,          # absolute tolerance on variables of nominal 1 (scaled by nominal)
    "solver": "auto",      # 'auto' | 'idas' | 'cvodes'
    "jit": False,          # C-compile the residual with the system compiler when present
    "max_step": 0.0,       # 0: unlimited
    "init": "fixed",       # 'fixed' (states at start values) | 'steady' (steady-state start)
    "quad_err_con": False, # include quadratures (mean flows, energies) in the error test
}
SIMULATION_UNITS = {"t_end": "s", "t_start": "s", "max_step": "s"}


@dataclass
class Circuit:
    name: str = "circuit"
    components: dict[str, ComponentSpec] = field(default_factory=dict)
    connections: list[Connection] = field(default_factory=list)
    closed: dict[str, Mark] = field(default_factory=dict)   # ports left open on purpose
    #: exposed ports of every sub-netlist instance: {instance: {port: flat port name}}
    instance_ports: dict[str, dict[str, str]] = field(default_factory=dict)
    simulation: dict[str, Any] = field(default_factory=lambda: dict(SIMULATION_DEFAULTS))
    file: str | None = None
    plots: list[str] = field(default_factory=list)
    #: exposed ports of a sub-netlist: external name -> internal dotted port
    ports: dict[str, str] = field(default_factory=dict)

    def add(self, name: str, type_name: str, params: dict | None = None, *,
            start: dict | None = None, fluid: str = "fluid", mark: Mark | None = None,
            **kw) -> Component:
        """Add a component from engineering-unit parameter values (strings or numbers),
        given as the dict ``params`` and/or as keywords."""
        params = {**(params or {}), **kw}
        mark = mark or Mark(self.file)
        if name in self.components:
            raise mark.error(NetlistError, "duplicate component name", component=name)
        try:
            cls = lookup(type_name)
        except HydrospiceError as e:
            raise mark.error(NetlistError, e.message, component=name) from None
        decl = cls.parameters()
        values = {}
        for k, raw in params.items():
            if k not in decl:
                close = difflib.get_close_matches(k, decl.keys(), n=2)
                hint = f" (did you mean {', '.join(close)}?)" if close else \
                    f" (known: {', '.join(decl)})"
                raise mark.error(NetlistError, f"unknown parameter of {type_name}{hint}",
                                 component=name, item=k)
            try:
                values[k] = decl[k].convert(raw)
            except HydrospiceError as e:
                raise mark.error(NetlistError, e.message, component=name, item=k) from None
        starts = {}
        for k, raw in (start or {}).items():
            starts[k] = raw if isinstance(raw, str) and raw in decl else _start_value(
                cls, k, raw, mark, name)
        try:
            inst = cls(name, values, starts, fluid=fluid)
        except HydrospiceError as e:
            raise mark.error(NetlistError, e.message, component=e.component or name,
                             item=e.item) from None
        self.components[name] = ComponentSpec(name, inst, mark)
        return inst

    def connect(self, *ports: str, mark: Mark | None = None):
        self.connections.append(Connection(list(ports), mark or Mark(self.file)))

    def close(self, port: str, mark: Mark | None = None):
        self.closed[port] = mark or Mark(self.file)


def _start_value(cls, key, raw, mark, name):
    """Start values are given in the unit of the variable (or port variable) they set."""
    unit = None
    vs = cls.variables()
    if key in vs:
        unit = vs[key].unit
    elif "." in key:
        port, var = key.split(".", 1)
        ps = cls.ports()
        if port in ps:
            try:
                unit = ps[port].domain.var(var).unit
            except KeyError:
                pass
    if unit is None:
        raise mark.error(NetlistError, f"no variable {key!r} in {cls.type_name}",
                         component=name, item=f"start.{key}")
    try:
        if isinstance(raw, (list, tuple)):
            return [parse_quantity(r, unit) for r in raw]
        return parse_quantity(raw, unit)
    except HydrospiceError as e:
        raise mark.error(NetlistError, e.message, component=name, item=f"start.{key}") from None
