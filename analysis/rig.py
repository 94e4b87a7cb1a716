"""The rig: a rig netlist built once, with its spec checked against the model; the one
definition of an operating point's periodic steady state and of what it is worth.

Every analysis runs on this class: maps (``analysis.maps``), compare and diagnose
(``analysis.evaluate``), calibration (``calibration.rig``), synthetic data
(``calibration.synthetic``) and series comparison (``analysis.series``). So one operating
point gives the same flows, torque and efficiencies whichever command asks
(tests/test_rig_consistency.py).

    rig = Rig.from_netlist("netlists/sh7v55_motor_rig.yaml")   # spec found beside it
    rec = rig.solve(Point(1000, 150, 1.0))                      # periodic steady state
    rec["values"]["eta_v"], rec["si"]["Q_high"]

The spec (``analysis.rigspec``) names the parameters that set the operating point and the
outputs that are the unit's flows, torque and port pressures. A point sets the parameters
(:meth:`Rig.overrides`: speed, the two pressures, displacement, follow-ups, and what a
measured point carries: its low pressure, viscosity, case pressure), in any of the four
quadrants (:meth:`Rig.quadrant`).

Periodic steady state (``analysis.periodic.PeriodicRunner``, one compiled integrator per
model and worker). The period is one shaft revolution, 60/n, by default (``period:
revolution``): the state returns to itself exactly (not to a permutation of the pistons),
so warm starts, cycle means and the ripple (peak-to-peak over the last period / mean) are
right for any rig, also one with once-per-revolution content (a piston or gap that differs,
a valve plate that is not n_p-symmetric, the shaft and bearings of the hydro-mechanical
model); the transient dies in physical time, so one revolution costs little more than a
pitch (measured on B1: 3 revolutions from a cold start). ``period: pitch`` (60/(n n_p)) is
there for strictly n_p-symmetric models. Convergence: every averaged output's cycle mean
changes by less than ``tol`` (default 1e-5) between two successive periods, relative to
max(|mean|, ``floor`` x the point's theoretical value of the output's kind): rho Q_th for a
mass flow, Q_th, M_th, dp Q_th for a power, dp for a pressure (:meth:`Rig.scales`; ``floor``
default 0.01). Without that floor a mean through zero never converges: the SH7V55-like
motor's torque at 25 % displacement, 25 bar and 2000 rpm is -0.4 N m (friction eats M_th =
6 N m), and relative to it the integration noise alone is above 1e-5.

Means (``means: quadrature``, the default): the averaged outputs that are not quadratures
of the model (the dynamometer torque, a port pressure) are integrated by the solver along
with the states, and every quadrature is under the solver's error control
(``quad_err_con: true``): the trapezoidal mean on the output grid used IDAS' interpolated
algebraic values (outside its error test), which left 1e-4 relative noise on the full
unit's torque at part load and up to 28 periods per point; with the integrated means 3.
``means: grid`` is the trapezoidal rule. ``settle`` (a fraction of a period, default 0):
integrated before the counted periods and discarded (``PeriodicRunner.run``): after a warm
start the port volumes' transient dies in it, so two periods converge instead of three (the
SH7V55-like spec: 0.15, about a pitch; the means agree with the 3-period answer to 1e-7 and
the traces are rotated onto the same phase). The integrator's tolerances default to rtol = atol
= 1e-8: the cycle means carry integration noise of about 1e-5 at the solver's usual 1e-6,
which would make a 1e-5 test a coin toss (measured on B1: ~1e-6 at 1e-8; on the full unit,
rtol 1e-7 shifts the means by up to 7e-6 relative and the near-zero torque point needs 31
periods). ``jit: true`` C-compiles the integrator once per model structure and settings on
the machine (``solver.integrate.make_integrator``'s on-disk cache). A point that does not
converge in ``max_periods``, or whose integration fails, is recorded with ``converged =
False``, its periods and the error: it is flagged, never silently kept, and it never
warm-starts a neighbour.

What a point is worth (:meth:`Rig.evaluate_si`). The efficiencies
(``library.bentaxis.efficiency``, the one home of their definitions) take the flow at the
high-pressure port (``Q_high``), the shaft torque, the drain, and the pressure difference AT
THE UNIT'S PORTS (the mean of ``p_high_port`` - ``p_low_port`` when the spec names them,
as a bench measures it next to the unit, ISO 4409; otherwise the point's dp). The rig's
sources are set to the point's pressures: the lines between a source and the unit are the
rig's, and their pressure drop is not the unit's.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import re
import time as _time
from pathlib import Path

import numpy as np

import hydrospice.library  # noqa: F401  (registers every component type)
from hydrospice.library.bentaxis import efficiency as eff
from hydrospice.library.laws import geometric_displacement
from hydrospice.ports.errors import HydrospiceError
from hydrospice.ports.units import parse_quantity
from hydrospice.solver import build
from hydrospice.solver.netlist import load_netlist_text
from hydrospice.solver.yamlmarks import vmark

from .grid import Grid
from .periodic import PeriodicRunner
from .rigderive import derive_map
from .rigoutputs import RigOutputs
from .rigspec import (AXES, MAP_FORMAT, MAP_KEYS, PERIODIC_DEFAULTS, MapError, MapSpec, Point,
                      _closest, _display, load_map_spec, netlist_text)

__all__ = ["Rig", "Point", "MapSpec", "MapError"]

CHAMBER_TYPES = ("bentaxis.ChamberSet", "bentaxis.VariableChamberSet")


class Rig(RigOutputs):
    """A rig spec checked against its built model: parameters of a point, outputs to
    average, the period, and the derived quantities (efficiencies, losses, ripple)."""

    def __init__(self, spec: MapSpec, model=None, periodic: dict | None = None):
        self.spec = spec
        if spec.map is None:             # no spec written: derived from the circuit
            self.model = model if model is not None else self._build()
            spec.map = derive_map(self.model.flat.circuit, self.model, spec.file)
            spec.derived = True
            model = self.model
        s = spec.map
        if not isinstance(s, dict):
            raise self.err("map: must be a mapping")
        for k in s:
            if k not in MAP_KEYS:
                raise self.err(f"unknown key {k!r}" + _closest(k, MAP_KEYS))
        self.model = model if model is not None else self._build()
        self.names = set(self.model.param_names)
        self.mode = s.get("mode", "motor")
        if self.mode not in ("pump", "motor"):
            raise self.err(f"mode: pump or motor, got {self.mode!r}", "mode")
        self.speed = self._params("speed", required=True)
        self.p_high = self._params("p_high", required=True)
        self._setup_p_low()
        self._setup_displacement()
        self._setup_follow()
        self.rho_name = s.get("rho", "fluid.rho0")
        mu = s.get("viscosity", "fluid.mu0" if "fluid.mu0" in self.names else None)
        self.mu_name = self._param_list(mu, "viscosity")[0] if mu else None
        self._setup_vg()
        self._setup_outputs()
        self._setup_periodic(periodic)
        self.default_grid = Grid.parse(s.get("grid"), Grid.seed(self.disp is not None))
        self.key = self._key()
        self._runner = None

    @classmethod
    def from_netlist(cls, netlist, *, spec=None, extra=None, overlays=(), overrides=None,
                     periodic=None) -> "Rig":
        """The rig of a netlist: its spec from ``spec`` (a file), from a ``map:`` block in the
        netlist or from a ``*_map.yaml`` beside it (``rigspec.load_map_spec``); ``extra``:
        components added at the top level (diagnosis candidates); ``periodic``: settings
        that replace the spec's (``{"tol": 1e-6}``)."""
        ms = load_map_spec(netlist, spec=spec, overrides=overrides)
        ms.overlays = tuple(overlays or ())
        if extra:
            ms = ms.with_extra(extra)
        return cls(ms, periodic=periodic)

    # ------------------------------------------------------------------ set-up
    def err(self, msg, item=None):
        """A MapError at the spec's line and column of ``item`` ("displacement.law")."""
        mark, d = None, self.spec.map
        for part in (item or "").split(".") if item else ():
            if not isinstance(d, dict) or part not in d:
                break
            mark, d = vmark(d, part, mark), d[part]
        return MapError(msg, file=self.spec.file, line=getattr(mark, "line", None),
                        column=getattr(mark, "column", None), component="map", item=item)

    def _build(self):
        ov = dict((self.spec.map or {}).get("set") or {})  # (a derived spec sets nothing)
        ov.update(self.spec.overrides)
        nl = Path(self.spec.netlist)
        text = netlist_text(nl, self.spec.embedded, self.spec.extra)
        c = load_netlist_text(text, file=str(nl), overlays=self.spec.overlays, overrides=ov)
        return build(c)

    def _param_list(self, v, item):
        names = [v] if isinstance(v, str) else v
        if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
            raise self.err("expected a parameter name or a list of them", item)
        for n in names:
            if n not in self.names:
                raise self.err(f"no parameter {n!r} in the model" + _closest(n, self.names),
                               item)
        return list(names)

    def _params(self, key, required=False):
        v = self.spec.map.get(key)
        if v is None:
            if required:
                raise self.err(f"{key}: is required (the parameter(s) it sets)", key)
            return []
        return self._param_list(v, key)

    def _quantity(self, v, unit, item):
        try:
            return parse_quantity(v, unit)
        except HydrospiceError as e:
            raise self.err(e.message, item) from None

    def value(self, name, p=None) -> float:
        """A parameter's value (SI) in ``p`` or in the netlist."""
        m = self.model
        return float((m.param_values if p is None else p)[m.param_index(name)])

    def _setup_p_low(self):
        s = self.spec.map
        pl = s.get("p_low")
        self.p_low_fixed = None
        if isinstance(pl, str) and pl.strip() not in self.names and re.search(r"\d", pl):
            self.p_low, self.p_low_fixed = [], self._quantity(pl, "Pa", "p_low")
        elif isinstance(pl, (int, float)) and not isinstance(pl, bool):
            self.p_low, self.p_low_fixed = [], float(pl)
        else:
            self.p_low = self._params("p_low")
        if "p_low_value" in s:
            self.p_low_fixed = self._quantity(s["p_low_value"], "Pa", "p_low_value")
        if self.p_low_fixed is None:
            self.p_low_fixed = self.value(self.p_low[0]) if self.p_low else 0.0

    def _setup_displacement(self):
        d = self.spec.map.get("displacement")
        self.disp = None
        if d is None:
            return
        if isinstance(d, (str, list)):
            d = {"param": d}
        if not isinstance(d, dict) or "param" not in d:
            raise self.err("displacement: {param: NAME, law: sin|linear, max: VALUE}",
                           "displacement")
        names = self._param_list(d["param"], "displacement.param")
        law = d.get("law", "sin")
        if law not in ("sin", "linear"):
            raise self.err(f"law: sin or linear, got {law!r}", "displacement.law")
        mx = self._quantity(d["max"], "rad" if law == "sin" else "1", "displacement.max") \
            if "max" in d else self.value(names[0])
        self.disp = {"params": names, "law": law, "max": mx}

    def _setup_follow(self):
        fol = self.spec.map.get("follow") or {}
        if not isinstance(fol, dict):
            raise self.err("follow: {param: axis}", "follow")
        self.follow = {}
        for k, v in fol.items():
            self._param_list(k, "follow")
            if v not in AXES:
                raise self.err(f"follow {k}: axis is one of {', '.join(AXES)}, got {v!r}",
                               "follow")
            if v == "displacement" and self.disp is None:
                raise self.err("follow: displacement needs displacement:", "follow")
            self.follow[k] = v

    def follow_displacement(self, names):
        """Parameters (of added components) that take the displacement axis' value too (a
        rig of fixed displacement: they keep their netlist values)."""
        if self.disp is None:
            return
        for n in names:
            self._param_list(n, "follow")
            self.follow[n] = "displacement"

    def _setup_periodic(self, replace):
        self.periodic = dict(PERIODIC_DEFAULTS)
        per = dict(self.spec.map.get("periodic") or {})
        per.update(replace or {})
        for k, v in per.items():
            if k not in PERIODIC_DEFAULTS:
                raise self.err(f"periodic: unknown setting {k!r}" + _closest(k, PERIODIC_DEFAULTS),
                               "periodic")
            self.periodic[k] = v
        pp = self.periodic
        if pp["period"] not in ("revolution", "pitch"):
            raise self.err("periodic.period: revolution or pitch", "periodic")
        if pp["means"] not in ("quadrature", "grid"):
            raise self.err("periodic.means: quadrature or grid", "periodic")
        if pp["jit"] is None:
            pp["jit"] = bool(self.model.flat.circuit.simulation.get("jit", False))
        for k in ("tol", "rtol", "atol", "floor", "settle"):
            pp[k] = float(pp[k])
        for k in ("n_per_period", "max_periods", "min_periods", "max_num_steps"):
            pp[k] = int(pp[k])

    # ------------------------------------------------------------------ the unit
    def _setup_vg(self):
        vg = self.spec.map.get("V_g", "auto")
        self.vg_fixed = None
        self.vg_comp = None
        comps = self.model.flat.circuit.components
        if isinstance(vg, dict):
            c = vg.get("chambers")
            if c not in comps:
                raise self.err(f"V_g: no component {c!r}" + _closest(str(c), comps), "V_g")
            self.vg_comp = c
        elif vg == "auto":
            cands = [n for n, c in comps.items() if c.instance.type_name in CHAMBER_TYPES]
            if len(cands) != 1:
                raise self.err("V_g: auto needs exactly one chamber set ("
                               f"{' or '.join(CHAMBER_TYPES)}), found {cands or 'none'}; give "
                               "V_g: {chambers: NAME} or V_g: 61 cm^3", "V_g")
            self.vg_comp = cands[0]
        else:
            self.vg_fixed = self._quantity(vg, "m^3", "V_g")
        self.n_p = None
        self.beta_name = None
        if self.vg_comp:
            inst = comps[self.vg_comp].instance
            self.n_p = int(inst.values["n_p"])
            if f"{self.vg_comp}.beta" in self.names:
                self.beta_name = f"{self.vg_comp}.beta"
            elif self.disp is None or self.disp["law"] != "sin":
                raise self.err(f"V_g: {self.vg_comp} has no beta parameter (its angle is an "
                               "input); give displacement: {..., law: sin, max: ANGLE} or "
                               "V_g: VALUE", "V_g")

    @property
    def unit(self) -> str:
        """Instance name of the unit (the sub-netlist holding the chamber set; "" at the top
        level), for names such as ``{unit}.case``."""
        c = self.vg_comp or str((self.spec.map.get("outputs") or {}).get("Q_high", ""))
        return c.rsplit(".", 1)[0] if "." in c else ""

    def V_g(self, p, point) -> float:
        """Geometric displacement at a point (m^3/rev)."""
        if self.vg_fixed is not None:
            return self.vg_fixed * point.x
        c = self.vg_comp
        D, R = self.value(f"{c}.D_pi", p), self.value(f"{c}.R_A", p)
        if self.beta_name:
            return float(geometric_displacement(self.n_p, D, R, self.value(self.beta_name, p)))
        # a chamber set whose angle is an input signal: the full displacement at the angle
        # given by displacement.max (law sin), scaled by the fraction
        return float(geometric_displacement(self.n_p, D, R, self.disp["max"])) * point.x

    def _key(self) -> str:
        m = self.model
        spec = {k: v for k, v in self.spec.map.items() if k != "grid"}
        blob = json.dumps({"format": MAP_FORMAT, "spec": spec, "overrides": self.spec.overrides,
                           "extra": self.spec.extra, "periodic": self.periodic,
                           "params": m.param_names,
                           "values": [float(v) for v in m.param_values],
                           "names": m.value_names + m.quad_names, "states": len(m.x),
                           "alg": len(m.z), "circuit": m.flat.circuit.name},
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    # ------------------------------------------------------------------ points
    def check_grid(self, grid):
        if self.disp is None and grid.displacement != (1.0,):
            raise self.err(f"this rig has a fixed displacement (no displacement: in its map "
                           f"spec); the grid asks for {grid.displacement}", "displacement")

    def quadrant(self, point: Point):
        """(mode, ports swapped, flow sign, torque sign) of a point on this spec. At the same
        direction of rotation the flow passes the unit the same way in both modes, so the
        other mode has its high pressure on the spec's low-pressure port; a negative speed
        reverses the flow and swaps them again."""
        mode = point.mode or self.mode
        if mode not in ("pump", "motor"):
            raise self.err(f"point {point.key}: mode pump or motor, got {mode!r}")
        flip = mode != self.mode
        rev = point.n < 0
        s = -1.0 if rev else 1.0
        swap = flip != rev
        if swap and not self.p_low:
            raise self.err(f"point {point.key} ({mode}, {'negative' if rev else 'positive'} "
                           "speed) needs the high pressure on the spec's low-pressure side, "
                           "which has no parameter (p_low: a fixed value)", "p_low")
        return mode, swap, s, s * (-1.0 if flip else 1.0)

    def direction(self, mode, high_port) -> float:
        """+1 or -1: the direction of rotation of a point in ``mode`` whose high pressure is
        on ``high_port`` (the spec's ``meters`` name its high port at positive speed)."""
        meters = self.spec.map.get("meters") or {}
        h0, l0 = meters.get("Q_high", "B"), meters.get("Q_low", "A")
        at_plus = h0 if (mode or self.mode) == self.mode else l0
        return 1.0 if high_port == at_plus else -1.0

    def axes(self, point: Point) -> dict:
        """The axes' values in SI: speed (rad/s, signed), p_high, p_low, dp (Pa),
        displacement (the parameter's value)."""
        w = point.n * math.pi / 30
        dp = point.dp * 1e5
        # a measured low pressure is set where the spec's low side is a parameter
        p_lo = float(point.p_low) if point.p_low is not None and self.p_low else \
            self.p_low_fixed
        ax = {"speed": w, "p_low": p_lo, "p_high": p_lo + dp, "dp": dp}
        if self.disp is not None:
            mx = self.disp["max"]
            ax["displacement"] = math.asin(min(1.0, point.x) * math.sin(mx)) \
                if self.disp["law"] == "sin" else point.x * mx
        return ax

    def overrides(self, point: Point) -> dict:
        """Every parameter the point sets, by name (SI)."""
        ax = self.axes(point)
        _, swap, _, _ = self.quadrant(point)
        # the values the spec's roles get: its p_high port is at the low pressure when swapped
        role = dict(ax)
        if swap:
            role["p_high"], role["p_low"] = ax["p_low"], ax["p_high"]
        ov = {n: ax["speed"] for n in self.speed}
        ov.update({n: role["p_low"] for n in self.p_low})
        ov.update({n: role["p_high"] for n in self.p_high})
        if self.disp is not None:
            ov.update({n: ax["displacement"] for n in self.disp["params"]})
        ov.update({n: role[a] for n, a in self.follow.items()})
        for n, v in point.set:
            if n not in self.names:
                raise self.err(f"point {point.key}: no parameter {n!r}" + _closest(n, self.names))
            ov[n] = float(v)
        return ov

    def params(self, point: Point, base=None) -> np.ndarray:
        """The parameter vector of a point: ``base`` ({name: SI value}, e.g. a candidate
        calibration) then the point's own parameters."""
        p = self.model.params(base)
        m = self.model
        for k, v in self.overrides(point).items():
            p[m.param_index(k)] = v
        return p

    def period(self, point: Point) -> float:
        T = 60.0 / abs(point.n)
        if self.periodic["period"] == "pitch":
            if not self.n_p:
                raise self.err("periodic.period: pitch needs the number of pistons (a "
                               "chamber-set component)", "periodic")
            T /= self.n_p
        return T

    def runner(self):
        if self._runner is None:
            pp = self.periodic
            quad = [n for n in self.averaged if n not in self.model.quad_names] \
                if pp["means"] == "quadrature" else []
            self._runner = PeriodicRunner(
                self.model, n_per_period=pp["n_per_period"],
                settings={"rtol": pp["rtol"], "atol": pp["atol"], "jit": pp["jit"],
                          "max_num_steps": pp["max_num_steps"],
                          "quad_err_con": bool(pp["quad_err_con"])}, quad_outputs=quad)
        return self._runner

    def output_units(self) -> dict:
        """Model name -> SI unit of every averaged output."""
        units = {name: u for name, _, _, u in list(self.outputs.values()) +
                 list(self.ripple.values())}
        for L in self.losses.values():
            units.update({name: u for name, _, u in L})
        return units

    def scales(self, point: Point, p=None) -> dict:
        """Absolute floors of the convergence test per averaged output: ``floor`` (default
        0.01) times the point's theoretical flow (mass flows: times rho), torque, power
        (dp Q_th) or pressure difference, by the output's unit; 0 for anything else. A mean
        near zero (the torque of a motor at part displacement and low pressure, where
        friction eats the theoretical torque) then converges to tol * floor of the
        theoretical value instead of chasing the integration noise relative to ~0."""
        p = self.params(point) if p is None else p
        f = self.periodic["floor"]
        if not f:
            return {}
        ax = self.axes(point)
        V_g = self.V_g(p, point)
        Q_th = abs(float(eff.theoretical_flow(V_g, ax["speed"])))
        M_th = abs(float(eff.theoretical_torque(V_g, ax["dp"])))
        rho = self.value(self.rho_name, p) if self.rho_name in self.names else 1.0
        by_unit = {"kg/s": rho * Q_th, "m^3/s": Q_th, "N*m": M_th, "W": ax["dp"] * Q_th,
                   "Pa": ax["dp"]}
        units = self.output_units()
        return {n: f * by_unit.get(units.get(n), 0.0) for n in self.averaged}

    def run_periodic(self, point: Point, xs0=None, zs0=None, p=None, periods=None,
                     t0=0.0):
        """(PeriodicResult, p) of one point: PeriodicRunner.run with the spec's settings.
        ``periods``: exactly that many (a finite-difference neighbour of an evaluation that
        took them: the same start, the same work, no convergence noise)."""
        pp = self.periodic
        p = self.params(point) if p is None else p
        lo, hi = (periods, periods) if periods else (pp["min_periods"], pp["max_periods"])
        r = self.runner().run(self.period(point), self.averaged, p=p, xs0=xs0, zs0=zs0,
                              t0=t0, tol=-1.0 if periods else pp["tol"], max_periods=hi,
                              min_periods=lo, scales=self.scales(point, p),
                              traces=[v[0] for v in self.ripple.values()],
                              settle=pp["settle"])
        if periods:
            r.converged = True
        return r, p

    # ------------------------------------------------------------------ results
    def evaluate_si(self, point: Point, p, averages) -> dict:
        """The point's worth from its cycle means (SI): the roles' means in the point's
        quadrant (``Q_high``, ``Q_low``, ``Q_drain`` volume flows, ``torque``, port
        pressures), ``dp`` at the unit's ports, ``w``, ``V_g``, ``Q_th``, ``M_th``, the
        efficiencies, and every loss (summed over its members). ``averages``: {model name:
        cycle mean}; what it lacks is NaN in the result (a calibration asks for eta_v or
        eta_hm alone)."""
        rho = self.value(self.rho_name, p) if self.rho_name in self.names else None
        mode, swap, s_q, s_m = self.quadrant(point)

        def mean(name, sign, unit):         # an output not averaged is NaN
            v = sign * averages.get(name, np.nan)
            return v / rho if unit == "kg/s" else v

        raw = {k: mean(n, sg, u) for k, (n, sg, q, u) in self.outputs.items()}
        for k, L in self.port_flows.items():
            raw[k] += sum(mean(a, sg, "kg/s") for a, sg in L)
        out = dict(raw)
        if swap:
            for a, b in (("Q_high", "Q_low"), ("p_high_port", "p_low_port")):
                if a in raw or b in raw:
                    out[a], out[b] = raw.get(b, np.nan), raw.get(a, np.nan)
        for k in ("Q_high", "Q_low"):
            if k in out:
                out[k] = s_q * out[k]
        out["torque"] = s_m * out["torque"]
        ax = self.axes(point)
        if "p_high_port" in out and "p_low_port" in out:
            dp = out["p_high_port"] - out["p_low_port"]
        else:
            dp = ax["dp"]
        w, V_g = ax["speed"], self.V_g(p, point)
        e = eff.efficiencies(mode, out["Q_high"], out["torque"], w, dp, V_g,
                             Q_dr=out.get("Q_drain"))
        out.update({"dp": dp, "w": w, "V_g": V_g, "mode": mode,
                    "Q_th": float(eff.theoretical_flow(V_g, w)),
                    "M_th": float(eff.theoretical_torque(V_g, dp))})
        out.update({k: float(v) for k, v in e.items()})
        for k, L in self.losses.items():
            out[k] = sum(mean(a, 1.0, uu) for a, _, uu in L)
        return out

    def units(self) -> dict:
        """Display unit of every result column."""
        u = {"n": "rpm", "dp": "bar", "displacement": "1", "converged": "-", "periods": "1"}
        for k, v in self.outputs.items():
            u[k] = _display(v[3])[1]
        for k, L in self.losses.items():
            u[k] = _display(L[0][2])[1]
        u.update({"p_high": "bar", "p_low": "bar", "dp_eff": "bar", "V_g": "cm^3",
                  "Q_th": "L/min", "M_th": "N*m", "eta_v": "1", "eta_hm": "1", "eta_t": "1"})
        if "Q_drain" in self.outputs:
            u["eta_v_drain"] = "1"
        u.update({"P_hyd": "kW", "P_mech": "kW", "P_loss": "kW"})
        for k in self.ripple:
            u[f"{k}_ripple"] = "1"
        u.update({"wall": "s", "start": "-", "error": "-"})
        return u

    def trace_units(self) -> dict:
        return {f"{k}_trace": _display(v[3])[1] for k, v in self.ripple.items()}

    def evaluate(self, point: Point, p, res) -> tuple[dict, dict, dict]:
        """(values in display units, traces of the last period, SI values) from a
        PeriodicResult."""
        si = self.evaluate_si(point, p, res.averages)
        rho = self.value(self.rho_name, p) if self.rho_name in self.names else None
        out = {}
        for k, (name, sign, q, u) in self.outputs.items():
            out[k] = si[k] * _display(u)[0]
        for k, L in self.losses.items():
            out[k] = si[k] * _display(L[0][2])[0]
        ax = self.axes(point)
        out.update({"p_high": ax["p_high"] * 1e-5, "p_low": ax["p_low"] * 1e-5,
                    "dp_eff": si["dp"] * 1e-5, "V_g": si["V_g"] * 1e6,
                    "Q_th": si["Q_th"] * 6e4, "M_th": si["M_th"]})
        out.update({k: si[k] for k in ("eta_v", "eta_hm", "eta_t", "eta_v_drain") if k in si})
        P_hyd, P_mech = abs(si["dp"] * si["Q_high"]), abs(si["torque"] * si["w"])
        out.update({"P_hyd": P_hyd * 1e-3, "P_mech": P_mech * 1e-3,
                    "P_loss": abs(P_hyd - P_mech) * 1e-3})
        traces = {}
        for k, (name, sign, q, u) in self.ripple.items():
            y = sign * np.asarray(res.values[name], float)
            mean = sign * res.averages[name]
            out[f"{k}_ripple"] = float((y.max() - y.min()) / abs(mean)) if mean else float("nan")
            if u == "kg/s":
                y = y / rho
            traces[f"{k}_trace"] = (y * _display(u)[0]).tolist()
        return out, traces, si

    def solve(self, point: Point, start: dict | None = None, p=None) -> dict:
        """One operating point from ``start`` ({xs, zs} or None: the model's start values):
        a checkpoint record (``values`` in display units, ``si`` in SI)."""
        t0 = _time.perf_counter()
        c0 = _time.process_time()
        began = _time.time()
        xs0 = np.asarray(start["xs"], float) if start else None
        zs0 = np.asarray(start["zs"], float) if start and start.get("zs") is not None else None
        rec = {"spec_key": self.key, "key": point.key, **point.to_dict(),
               "start": start.get("from", "warm") if start else "cold", "pid": os.getpid()}
        try:
            res, p = self.run_periodic(point, xs0, zs0, p=p)
            values, traces, si = self.evaluate(point, p, res)
            rec.update(converged=bool(res.converged), periods=int(res.periods), error=None,
                       values=values, traces=traces, si=_plain(si),
                       raw={k: float(v) for k, v in res.averages.items()},
                       xs_end=[float(v) for v in res.xs_end],
                       zs_end=[float(v) for v in res.zs_end], steps=int(res.steps),
                       settle=float(res.settle))
            if not all(np.isfinite(v) for v in values.values()):
                rec["converged"] = False
                rec["error"] = "non-finite results"
        except HydrospiceError as e:
            rec.update(converged=False, periods=0, error=str(e), values={}, traces={}, raw={},
                       si={}, xs_end=None, zs_end=None)
        rec["wall"] = _time.perf_counter() - t0
        rec["cpu"] = _time.process_time() - c0      # this process's CPU seconds (load-proof)
        rec["began"] = began                  # epoch seconds (a timeline of the workers)
        return rec


def _plain(d: dict) -> dict:
    return {k: (float(v) if isinstance(v, (int, float, np.floating)) else v)
            for k, v in d.items()}
