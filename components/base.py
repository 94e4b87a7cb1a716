"""How a component is written.

A component is one small Python class: declared ports, parameters and variables as class
attributes, a docstring with its theory, and an ``equations`` method that writes residuals
with numpy-like CasADi ``SX`` expressions::

    class Orifice(Component, type_name="hydraulic.Orifice"):
        '''Sharp-edged orifice, flow-number law of the seed's Eq. (3).'''
        a = Hydraulic()
        b = Hydraulic()
        A = Param("m^2", 1e-5, "opening area", min=0)

        def equations(self, m):
            mdot = orifice_mass_flow(self.fluid, self.a.p, self.b.p, self.A, ...)
            m.eq(self.a.m, mdot)       # residual a.m - mdot = 0
            m.eq(self.b.m, -mdot)

Inside ``equations`` every declaration is bound to symbols: ``self.a.p`` is the pressure of
port ``a`` (an ``(n, 1)`` SX column for a width-n port, ``(n, 3)`` for 3D vectors),
``self.A`` a parameter symbol, ``self.n_p`` the Python value of a structural parameter.
``m.der(x)`` is the exact time derivative of any expression, ``m.t`` is time,
``m.output(...)`` declares a derived output computed after the run, ``m.integral(...)`` a
quadrature (delivered volume, energy). Variables that appear under ``der`` become states.

``type_name`` registers the class for netlists (``type: hydraulic.Orifice``). A user's own
component is the same kind of class in their own file, listed under ``plugins:`` in the
netlist; importing the file registers it.
"""
from __future__ import annotations

import difflib
import inspect
import textwrap
from dataclasses import dataclass
from typing import Any, ClassVar

import casadi as ca

from hydrospice.ports.domains import Port
from hydrospice.ports.errors import ParameterError
from hydrospice.ports.units import parse_quantity

REGISTRY: dict[str, type["Component"]] = {}


@dataclass
class Param:
    """A parameter declaration.

    ``unit`` is the SI unit the value is stored in (netlist strings are converted to it).
    ``structural`` parameters (ints such as ``n_p``, strings, flags) are Python values fixed
    at build time; all others become symbols, changeable without rebuilding.
    ``array=True`` parameters hold a list (a table's column) of fixed length.
    """
    unit: str = "1"
    default: Any = None
    doc: str = ""
    min: float | None = None
    max: float | None = None
    structural: bool = False
    array: bool = False
    choices: tuple | None = None
    name: str = ""
    #: parameters that the netlist need not give because nothing uses them by default
    required: bool = False

    def __set_name__(self, owner, name):
        self.name = name

    def convert(self, raw) -> Any:
        """Netlist value -> SI value (float, list of floats, or structural Python value)."""
        if self.structural:
            if self.choices is not None:
                if raw not in self.choices:
                    raise ParameterError(f"expected one of {list(self.choices)}, got {raw!r}")
                return raw
            if isinstance(self.default, bool):
                if not isinstance(raw, bool):
                    raise ParameterError(f"expected true or false, got {raw!r}")
                return raw
            if isinstance(self.default, int):
                if isinstance(raw, bool) or not (isinstance(raw, int) or
                                                 (isinstance(raw, float) and raw.is_integer())):
                    raise ParameterError(f"expected an integer, got {raw!r}")
                v = int(raw)
                self._check_bounds(v)
                return v
            return raw
        if self.array:
            if not isinstance(raw, (list, tuple)) or len(raw) == 0:
                raise ParameterError(f"expected a non-empty list of values in {self.unit}, "
                                     f"got {raw!r}")
            vals = [parse_quantity(r, self.unit) for r in raw]
            for v in vals:
                self._check_bounds(v)
            return vals
        v = parse_quantity(raw, self.unit)
        self._check_bounds(v)
        return v

    def _check_bounds(self, v):
        if self.min is not None and v < self.min:
            raise ParameterError(f"value {v:g} {self.unit} below the minimum {self.min:g}")
        if self.max is not None and v > self.max:
            raise ParameterError(f"value {v:g} {self.unit} above the maximum {self.max:g}")


@dataclass
class Var:
    """An internal variable (width and 3D size like ports). ``start`` is a number or the
    name of a parameter; for a state it is the initial value (``fixed=True``) or a guess."""
    unit: str = "1"
    start: Any = 0.0
    doc: str = ""
    width: int | str = 1
    size: int = 1
    fixed: bool = True
    nominal: float = 1.0
    priority: int = 0
    limits: tuple | None = None
    name: str = ""

    def __set_name__(self, owner, name):
        self.name = name


class PortView:
    """Bound port: attribute per port variable (``.p``, ``.m``, ``.r``, ``.f``, ...)."""

    def __init__(self, decl: Port, width: int, owner: str):
        self.decl = decl
        self.width = width
        self.owner = owner
        self.vars: dict[str, ca.SX] = {}

    def __getattr__(self, item):
        try:
            return self.__dict__["vars"][item]
        except KeyError:
            raise AttributeError(item) from None

    @property
    def domain(self):
        return self.decl.domain


class Component:
    """Base class of all components. See the module docstring."""

    type_name: ClassVar[str] = ""
    kind: ClassVar[str] = "component"      # 'component' | 'medium'

    def __init_subclass__(cls, type_name: str | None = None, **kw):
        super().__init_subclass__(**kw)
        if type_name:
            cls.type_name = type_name
            REGISTRY[type_name] = cls

    # ------------------------------------------------------------------ declarations
    @classmethod
    def declared(cls, kind):
        out = {}
        for klass in reversed(cls.__mro__):
            for k, v in vars(klass).items():
                if isinstance(v, kind):
                    out[k] = v
        return out

    @classmethod
    def ports(cls) -> dict[str, Port]:
        return cls.declared(Port)

    @classmethod
    def parameters(cls) -> dict[str, Param]:
        return cls.declared(Param)

    @classmethod
    def variables(cls) -> dict[str, Var]:
        return cls.declared(Var)

    # ------------------------------------------------------------------ instances
    def __init__(self, name: str, values: dict[str, Any] | None = None,
                 starts: dict[str, Any] | None = None, fluid: str = "fluid"):
        """``values``: SI values (already converted) for some parameters; others default."""
        self.name = name
        self.values: dict[str, Any] = {}
        decl = self.parameters()
        values = dict(values or {})
        for k in values:
            if k not in decl:
                raise ParameterError(f"unknown parameter (known: {', '.join(decl) or 'none'})",
                                     component=name, item=k)
        for k, p in decl.items():
            if k in values:
                self.values[k] = values[k]
            elif p.default is None:
                raise ParameterError(f"missing parameter ({p.unit}: {p.doc})",
                                     component=name, item=k)
            else:
                self.values[k] = p.default if p.structural else (
                    list(map(float, p.default)) if p.array else float(p.default))
        self.starts = dict(starts or {})
        self.fluid_name = fluid
        self.fluid = None
        self.validate()

    def validate(self):
        """Check parameter combinations; raise ParameterError(component=, item=)."""

    def width_of(self, w) -> int:
        if isinstance(w, int):
            return w
        v = self.values.get(w)
        if not isinstance(v, int):
            raise ParameterError(f"width {w!r} is not an integer structural parameter",
                                 component=self.name)
        return v

    def bind(self, table, fluid=None):
        """Create this instance's symbols in ``table`` and attach them as attributes."""
        self.fluid = fluid
        self._table = table
        for k, p in self.parameters().items():
            if p.structural:
                object.__setattr__(self, k, self.values[k])
            else:
                object.__setattr__(self, k, table.new_param(
                    f"{self.name}.{k}", self.name, p.unit, self.values[k], p.min, p.max, p.doc))
        self.port_views: dict[str, PortView] = {}
        for k, port in self.ports().items():
            width = self.width_of(port.width)
            view = PortView(port, width, self.name)
            for pv in port.domain.variables:
                unit = port.unit if (port.unit and pv.kind in ("input", "output")) else pv.unit
                start = self._start_for(f"{k}.{pv.name}", _default_start(pv.name))
                view.vars[pv.name] = table.new_var(f"{self.name}.{k}.{pv.name}", self.name, unit,
                                                   width, pv.size, start=start, fixed=False,
                                                   kind="port", limits=pv.limits,
                                                   nominal=1e6 if pv.unit == "Pa" else 1.0,
                                                   user_start=f"{k}.{pv.name}" in self.starts)
            self.port_views[k] = view
            object.__setattr__(self, k, view)
        for k, v in self.variables().items():
            width = self.width_of(v.width)
            start = self._start_for(k, v.start)
            object.__setattr__(self, k, table.new_var(
                f"{self.name}.{k}", self.name, v.unit, width, v.size, start=start, fixed=v.fixed,
                nominal=v.nominal, priority=v.priority, doc=v.doc,
                limits=v.limits or (((-1e7, 1e10)) if v.unit == "Pa" else None),
                user_start=k in self.starts))

    def _start_for(self, key, default):
        s = self.starts.get(key, default)
        if isinstance(s, str):
            if s in self.parameters():
                return getattr(self, s) if not self.parameters()[s].structural else self.values[s]
            raise ParameterError(f"start value refers to unknown parameter {s!r}",
                                 component=self.name, item=key)
        return s

    def equations(self, m):
        raise NotImplementedError

    # ------------------------------------------------------------------ documentation
    @classmethod
    def doc(cls) -> str:
        lines = [f"{cls.type_name}", "=" * len(cls.type_name),
                 textwrap.dedent(inspect.getdoc(cls) or "").strip(), "", "Ports:"]
        for k, p in cls.ports().items():
            extra = f" frame {p.frame}" if p.frame else ""
            w = f" width {p.width}" if p.width != 1 else ""
            lines.append(f"  {k:12s} {p.domain.name}{w}{extra}{' (optional)' if p.optional else ''}"
                         f"  {p.doc}")
        lines.append("Parameters:")
        for k, p in cls.parameters().items():
            rng = ""
            if p.min is not None or p.max is not None:
                rng = f" [{'' if p.min is None else f'{p.min:g}'}, {'' if p.max is None else f'{p.max:g}'}]"
            lines.append(f"  {k:12s} {p.unit:8s} default {p.default!r}{rng}  {p.doc}")
        vs = cls.variables()
        if vs:
            lines.append("Variables:")
            for k, v in vs.items():
                lines.append(f"  {k:12s} {v.unit:8s} {v.doc}")
        return "\n".join(lines)


def _default_start(varname: str) -> float:
    # absolute pressures start at atmosphere; everything else at zero
    return 1.0e5 if varname == "p" else 0.0


def lookup(type_name: str) -> type[Component]:
    """Registry lookup with the closest names in the error."""
    try:
        return REGISTRY[type_name]
    except KeyError:
        close = difflib.get_close_matches(type_name, REGISTRY.keys(), n=3, cutoff=0.5)
        hint = f"; did you mean {', '.join(close)}?" if close else \
            "; run `hydrospice list` for the library"
        raise ParameterError(f"unknown component type {type_name!r}{hint}") from None


class Medium(Component):
    """A fluid: a component without ports that gives property laws to hydraulic components.

    Subclasses implement ``rho(p)``, ``bulk(p)`` (effective bulk modulus B of Eq. 1-2),
    ``mu(p)`` (dynamic viscosity); ``nu(p) = mu/rho``. The laws are SX expressions of the
    pressure and the medium's parameter symbols, so fluid properties can be calibrated.
    """
    kind: ClassVar[str] = "medium"

    def equations(self, m):
        pass

    def rho(self, p):
        raise NotImplementedError

    def bulk(self, p):
        raise NotImplementedError

    def mu(self, p):
        raise NotImplementedError

    def nu(self, p):
        return self.mu(p) / self.rho(p)
