"""Measured temperatures of a calibration's points -> model parameters (the problem file's
``rig.temperature``): the fluid's temperature parameter, or a viscosity by Walther's law."""
from __future__ import annotations

import math

from hydrospice.library.laws import walther_viscosity
from hydrospice.ports.errors import HydrospiceError

__all__ = ["Temperature"]


class Temperature:
    """A measured temperature -> model parameters (``rig.temperature`` of the problem file).

    ``{param: fluid.T}``: the model's own temperature parameter (``fluid.MineralOil``: its
    viscosity, density and air content follow T); ``{viscosity: fluid.mu0, nu40, nu100[,
    rho]}``: a fluid with a constant viscosity gets mu = nu(T) rho, nu(T) by the Walther
    equation (ASTM D341) through the data-sheet points nu40 (40 C) and nu100 (100 C) -
    ``library.laws.walther_viscosity``, the one home of that law; rho: the
    given density, else the model's ``fluid.rho0``. ``column``: T_oil (default), T_A, T_B,
    T_dr, or ``high`` (the high-pressure port's). Without a ``temperature:`` block a model
    parameter ``fluid.T`` is set from the rows' T_oil when they have one. Rows without the
    temperature keep the netlist's value (noted)."""

    def __init__(self, spec: dict, model, speed=()):
        m = model
        spec = dict(spec or {})
        self.auto = not spec
        if self.auto and "fluid.T" in m.param_names:
            spec = {"param": "fluid.T"}
        self.column = spec.get("column", "T_oil")

        def index(key):
            if not spec.get(key):
                return None
            try:
                return m.param_index(spec[key])
            except HydrospiceError as exc:
                raise HydrospiceError(f"rig.temperature.{key}: {exc.message}") from None
        self.param_i = index("param")
        self.visc_i = index("viscosity")
        self.nu40, self.nu100 = spec.get("nu40"), spec.get("nu100")
        rho = spec.get("rho")
        if rho is None and self.visc_i is not None and "fluid.rho0" in m.param_names:
            rho = float(m.param_values[m.param_index("fluid.rho0")])
        self.rho = rho
        self.active = self.param_i is not None or self.visc_i is not None

    def temperature(self, pt):
        col = self.column
        if col == "high":
            col = "T_B" if pt.high_port == "B" else "T_A"
        v = (pt.raw or {}).get(col)
        return None if v is None or not math.isfinite(v) else float(v), col

    def viscosity(self, T):
        nu = walther_viscosity(self.nu40, self.nu100, T)
        return float(nu) * float(self.rho)

    def apply(self, p, pt) -> list:
        """Write the point's temperature into ``p``; notes."""
        if not self.active:
            return []
        T, col = self.temperature(pt)
        if T is None:
            return [] if self.auto else [f"{pt.file}:{pt.line}: no {col}: the netlist's "
                                         "temperature / viscosity is used"]
        if self.param_i is not None:
            p[self.param_i] = T
        if self.visc_i is not None:
            p[self.visc_i] = self.viscosity(T)
        return []
