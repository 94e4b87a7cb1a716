"""The symbol table shared by components and the solver.

Every model quantity is a CasADi ``SX`` scalar symbol with a readable, unique name:
``"unit.chambers.p[3]"`` (element 3 of a width-n variable), ``"rig.shaft.B.f[2].y"``
(y component of a 3D vector). Derivatives are symbols too, ``"der(unit.chambers.p[3])"``,
created on demand; ``der`` of an expression is the exact chain rule over the symbols it
depends on (used by components for accelerations and by index reduction for differentiated
equations). Parameters are symbols with numeric defaults, so a sweep or a calibration
changes values without rebuilding anything.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca

AXES = ("x", "y", "z")


@dataclass
class ScalarVar:
    sym: ca.SX
    name: str
    component: str
    unit: str
    start: object = 0.0          # float or SX expression of parameters
    fixed: bool = False          # start is an initial condition that must hold
    nominal: float = 1.0
    priority: int = 0            # state selection: higher = prefer as state
    der_of: int | None = None    # index of the variable this is the derivative of
    der: int | None = None       # index of this variable's derivative symbol
    doc: str = ""
    kind: str = "var"            # 'var' | 'port' | 'der'
    limits: tuple | None = None  # plausible range, checked on results
    user_start: bool = False     # the start came from the netlist (start:), not a default
    init_pin: bool = False       # an unknown whose start must hold at t0 (initial equation)
    init_free: bool = False      # a state solved at t0 (from the init_pin equations)


@dataclass
class ScalarParam:
    sym: ca.SX
    name: str
    component: str
    unit: str
    value: float
    lower: float | None = None
    upper: float | None = None
    doc: str = ""
    discrete: bool = False       # changed by events only


@dataclass
class SymbolTable:
    t: ca.SX = field(default_factory=lambda: ca.SX.sym("time"))
    vars: list[ScalarVar] = field(default_factory=list)
    params: list[ScalarParam] = field(default_factory=list)
    index: dict[str, int] = field(default_factory=dict)       # var name -> index
    pindex: dict[str, int] = field(default_factory=dict)      # param name -> index

    # ------------------------------------------------------------------ creation
    @staticmethod
    def element_names(name: str, width: int, size: int) -> list[list[str]]:
        rows = []
        for i in range(width):
            base = f"{name}[{i}]" if width > 1 else name
            if size == 1:
                rows.append([base])
            else:
                rows.append([f"{base}.{AXES[j]}" if size == 3 else f"{base}[{j}]"
                             for j in range(size)])
        return rows

    def new_var(self, name: str, component: str, unit: str, width: int = 1, size: int = 1,
                start=0.0, fixed=False, nominal=1.0, priority=0, doc="", kind="var",
                limits=None, user_start=False) -> ca.SX:
        """Create a (width x size) block of scalar variables; returns the SX matrix."""
        names = self.element_names(name, width, size)
        starts = _broadcast(start, width, size)
        rows = []
        for i, row in enumerate(names):
            cells = []
            for j, nm in enumerate(row):
                if nm in self.index:
                    raise KeyError(f"duplicate variable {nm}")
                s = ca.SX.sym(nm)
                self.index[nm] = len(self.vars)
                self.vars.append(ScalarVar(s, nm, component, unit, starts[i][j], fixed,
                                           nominal, priority, doc=doc, kind=kind,
                                           limits=limits, user_start=user_start))
                cells.append(s)
            rows.append(ca.horzcat(*cells))
        return ca.vertcat(*rows)

    def new_param(self, name: str, component: str, unit: str, value, lower=None, upper=None,
                  doc="") -> ca.SX:
        """A scalar (float) or vector (list) parameter symbol with its value."""
        if isinstance(value, (list, tuple)):
            syms = [self._param1(f"{name}[{k}]", component, unit, float(v), lower, upper, doc)
                    for k, v in enumerate(value)]
            return ca.vertcat(*syms)
        return self._param1(name, component, unit, float(value), lower, upper, doc)

    def _param1(self, name, component, unit, value, lower, upper, doc):
        if name in self.pindex:
            raise KeyError(f"duplicate parameter {name}")
        s = ca.SX.sym(name)
        self.pindex[name] = len(self.params)
        self.params.append(ScalarParam(s, name, component, unit, value, lower, upper, doc))
        return s

    # ------------------------------------------------------------------ derivatives
    def var_of(self, s: ca.SX) -> int | None:
        if s.is_symbolic():
            return self.index.get(s.name())
        return None

    def der_index(self, k: int) -> int:
        """Index of der(var k), created on first use."""
        v = self.vars[k]
        if v.der is None:
            nm = f"der({v.name})"
            s = ca.SX.sym(nm)
            self.index[nm] = len(self.vars)
            unit = f"({v.unit})/s" if v.unit not in ("1", "") else "1/s"
            self.vars.append(ScalarVar(s, nm, v.component, unit, 0.0, False, v.nominal,
                                       v.priority, der_of=k, doc=f"time derivative of {v.name}",
                                       kind="der"))
            v.der = len(self.vars) - 1
        return v.der

    def der(self, expr: ca.SX) -> ca.SX:
        """Exact time derivative of an SX expression (chain rule over variables and time)."""
        expr = ca.SX(expr)
        shape = expr.shape
        flat = ca.vec(expr)
        deps = ca.symvar(flat)
        dvars, ders = [], []
        for s in deps:
            if s.name() == self.t.name():
                continue
            k = self.index.get(s.name())
            if k is None:
                continue          # a parameter: constant in time
            dvars.append(s)
            ders.append(self.vars[self.der_index(k)].sym)
        out = ca.jacobian(flat, self.t)
        if dvars:
            V = ca.vertcat(*dvars)
            out = out + ca.jtimes(flat, V, ca.vertcat(*ders))
        return ca.reshape(out, shape[0], shape[1])

    def sym_of(self, name: str) -> ca.SX:
        return self.vars[self.index[name]].sym


def _broadcast(start, width, size):
    """Turn a start value (scalar, list over width, list of 3-vectors, SX) into width x size."""
    if isinstance(start, ca.SX):
        if start.numel() == 1:
            return [[start] * size for _ in range(width)]
        if start.shape == (width, size):
            return [[start[i, j] for j in range(size)] for i in range(width)]
        if start.numel() == width and size == 1:
            return [[start[i]] for i in range(width)]
        raise ValueError(f"start of shape {start.shape} does not fit ({width}, {size})")
    if isinstance(start, (list, tuple)):
        if len(start) == width and size == 1:
            return [[s] for s in start]
        if len(start) == size and width == 1:
            return [list(start)]
        if len(start) == width and all(isinstance(s, (list, tuple)) and len(s) == size
                                        for s in start):
            return [list(s) for s in start]
        raise ValueError(f"start {start!r} does not fit ({width}, {size})")
    return [[start] * size for _ in range(width)]
