"""The rig spec: which parameters of a rig netlist set the operating point, and which outputs
are the unit's flows, torque and port pressures.

One spec serves every analysis of the rig (``analysis.rig.Rig``): maps, compare, diagnose,
calibrate, synthetic data and series comparison.

A *rig* is any netlist in which a few symbolic parameters set the operating point. A small
YAML ``map:`` spec names them, so a sweep changes parameter values (``model.params``) and
never rebuilds the model:

.. code-block:: yaml

    netlist: b1_bent_axis_fluid.yaml          # relative to this file ("hydrospice:" works)
    map:
      mode: motor                              # or pump (efficiency definitions)
      speed: dyno.w0                           # rad/s parameter(s) set from the speed axis
      p_high: supply.p                         # set to p_low + dp
      p_low: tank.p                            # kept at its netlist value (or p_low_value:)
      displacement: {param: unit.chambers.beta, law: sin}   # fraction x -> beta
      follow: {unit.vol_B.p0: p_high, unit.chambers.p0: p_high, unit.vol_A.p0: p_low}
      outputs:                                 # cycle means; a leading "-" flips the sign
        Q_high: unit.meter_B.mass              # flow INTO the unit at its high-pressure port
        Q_low: -unit.meter_A.mass              # flow OUT of the unit at its low-pressure port
        Q_drain: unit.meter_case.mass
        torque: unit.chambers.int_M_kin        # shaft torque, motor: delivered, pump: taken
        p_high_port: unit.vol_B.p              # optional: dp for the efficiencies at the ports
        p_low_port: unit.vol_A.p
      losses: auto                             # or {name: quadrature or output}
      ripple: {torque: unit.chambers.M_kin, flow: unit.meter_B.Q}
      grid: {speed: [250, 500, 1000], dp: [25, 100, 200], displacement: [1.0]}
      periodic: {period: revolution, tol: 1.0e-5, rtol: 1.0e-8, atol: 1.0e-8}

The spec lives in its own file (``netlists/*_rig_map.yaml``, found next to the rig netlist)
or as a ``map:`` block inside the rig netlist (removed before the netlist is read, line
numbers kept). Every name is checked against the built model, with the closest names in the
message.

Keys
----
``speed``, ``p_high``, ``p_low``: a parameter name or a list of them (all get the value).
``p_low`` may also be a fixed quantity ("1 bar") when no parameter sets it; the low pressure
stays constant over the map and p_high = p_low + dp. ``displacement``: ``param`` (one or a
list), ``law`` ``sin`` (a bent-axis or swash angle: param = asin(x sin(max))) or ``linear``
(param = x max), ``max`` (default: the netlist's value). Without it the rig has a fixed
displacement and the map's displacement axis is [1.0]; a displacement that needs another
model structure is another build (``set:`` overrides, another spec). ``follow``: other
parameters set from an axis (``speed``, ``p_high``, ``p_low``, ``dp``, ``displacement``) -
start values near the answer make cold starts short. ``set``: netlist overrides (as
``--set``) applied before the build. ``V_g``: ``auto`` (default: from the one chamber-set
component, at the point's parameters: V_g = n_p A_pi 2 R_A sin(beta)), ``{chambers: NAME}``
or a quantity at full displacement (scaled by x). ``rho``: the density parameter that turns
mass into volume flow (default ``fluid.rho0``). ``losses: auto``: every quadrature whose name
says gap, leak, loss, fric, drag, churn, visc or dissip, and every declared output whose
name says loss (a power), under the unit's instance (``loss_scope``, default the first part
of Q_high's name), each its own column (elements of a vector summed).

Quadrants. A spec is written for one mode and one direction of rotation (``mode``, positive
speed; the ports its ``p_high`` / ``p_low`` parameters feed). A point may ask for the other
mode or a negative speed (a four-quadrant bench, or a pump test on a motor rig): at the same
direction of rotation the flow goes through the unit the same way, so a pump point on a motor
spec has its high pressure on the spec's low-pressure port; a negative speed reverses the flow
and swaps the ports again. :meth:`Rig.quadrant` then swaps the pressures the parameters get
and the roles of the outputs (``Q_high`` <-> ``Q_low``, ``p_high_port`` <-> ``p_low_port``)
with the signs of the flows (speed) and of the torque (speed x mode): the same rig and the same
build serve all four quadrants, as long as the spec's low-pressure side is a parameter.
``viscosity``: the parameter a measured viscosity sets (default ``fluid.mu0`` where it
exists).
"""
from __future__ import annotations

import difflib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from hydrospice.ports.errors import HydrospiceError
from hydrospice.solver.netlist import netlist_path
from hydrospice.solver.yamlmarks import read_yaml

__all__ = ["MapError", "MapSpec", "Point", "load_map_spec", "find_map_spec", "MAP_KEYS",
           "ROLE_OUTPUTS", "AXES", "PERIODIC_DEFAULTS"]

MAP_KEYS = ("mode", "speed", "p_high", "p_low", "p_low_value", "displacement", "follow",
            "set", "V_g", "rho", "viscosity", "outputs", "meters", "losses", "loss_scope",
            "ripple", "grid", "periodic")
ROLE_OUTPUTS = ("Q_high", "Q_low", "Q_drain", "torque", "p_high_port", "p_low_port")
AXES = ("speed", "p_high", "p_low", "dp", "displacement")
PERIODIC_DEFAULTS = {"period": "revolution", "tol": 1e-5, "n_per_period": 360,
                     "max_periods": 60, "min_periods": 2, "rtol": 1e-8, "atol": 1e-8,
                     "jit": None, "max_num_steps": 200000, "means": "quadrature",
                     "floor": 0.01, "quad_err_con": True, "settle": 0.0}
#: name parts of quadratures that are loss terms (losses: auto)
LOSS_QUAD = re.compile(r"(gap|leak|loss|fric|drag|churn|visc|dissip)", re.I)
#: name parts of declared outputs that are loss terms (losses: auto)
LOSS_OUTPUT = re.compile(r"loss", re.I)
MAP_FORMAT = 1


class MapError(HydrospiceError):
    """A map spec or grid that cannot be used."""


def _closest(name, names):
    c = difflib.get_close_matches(name, list(names), n=3)
    return f"; did you mean {', '.join(c)}?" if c else ""


# ====================================================================== operating point
@dataclass(frozen=True)
class Point:
    """An operating point: the map's axes (display units) and, for a measured point, what
    else the bench set. ``n`` < 0: the other direction of rotation; ``mode``: pump or motor
    (None: the spec's); ``p_low``: the measured low pressure (Pa; None: the spec's);
    ``set``: ((parameter, SI value), ...) also set at this point (a measured viscosity, a
    case pressure, a temperature)."""
    n: float                 # rpm
    dp: float                # bar
    x: float                 # displacement fraction
    index: tuple = ()        # (i_displacement, i_dp, i_speed) in the grid
    mode: str | None = None
    p_low: float | None = None
    set: tuple = ()

    @property
    def key(self) -> str:
        k = f"n={self.n:.12g}|dp={self.dp:.12g}|x={self.x:.12g}"
        if self.mode:
            k += f"|mode={self.mode}"
        if self.p_low is not None:
            k += f"|p_low={self.p_low:.12g}"
        return k + "".join(f"|{n}={v:.12g}" for n, v in self.set)

    def to_dict(self):
        d = {"n": self.n, "dp": self.dp, "x": self.x}
        if self.mode:
            d["mode"] = self.mode
        if self.p_low is not None:
            d["p_low"] = self.p_low
        if self.set:
            d["set"] = [list(kv) for kv in self.set]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Point":
        return cls(float(d["n"]), float(d["dp"]), float(d["x"]), (), d.get("mode"),
                   d.get("p_low"), tuple((str(k), float(v)) for k, v in d.get("set", ())))


# ====================================================================== spec
@dataclass
class MapSpec:
    """A rig: the netlist and the ``map:`` section, raw (checked by :class:`Rig`)."""
    netlist: str                         # absolute path of the rig netlist
    map: dict | None                     # the map: section (None: derived from the circuit)
    file: str                            # where the spec was written
    embedded: bool = False               # map: inside the netlist (removed before loading)
    overrides: dict = field(default_factory=dict)   # --set, after the spec's set:
    extra: dict = field(default_factory=dict)       # components added to the netlist
    overlays: tuple = ()                            # overlay files, before the overrides
    derived: bool = False                           # map: derived from the circuit

    def payload(self) -> dict:
        """What a worker needs to build the same rig (plain, picklable)."""
        return {"netlist": self.netlist, "map": self.map, "file": self.file,
                "embedded": self.embedded, "overrides": dict(self.overrides),
                "extra": dict(self.extra), "overlays": [str(o) for o in self.overlays]}

    @classmethod
    def from_payload(cls, d: dict) -> "MapSpec":
        return cls(d["netlist"], d["map"], d["file"], d["embedded"], dict(d["overrides"]),
                   dict(d.get("extra") or {}), tuple(d.get("overlays") or ()))

    def with_extra(self, extra: dict) -> "MapSpec":
        """The same rig with components added (``{name: netlist mapping with connect:}``,
        as if their lines were in the netlist)."""
        return MapSpec(self.netlist, self.map, self.file, self.embedded, dict(self.overrides),
                       {**self.extra, **extra}, self.overlays)


def _read_yaml(path: Path):
    """A spec or rig file with marks (``solver.yamlmarks``, the one YAML loader)."""
    return read_yaml(Path(path), error=MapError, what="map spec")


def find_map_spec(netlist) -> Path | None:
    """The map spec of a rig netlist that has no ``map:`` block: ``STEM_map.yaml``,
    ``STEM_rig_map.yaml`` or any ``*_map.yaml`` beside it whose ``netlist:`` is this file."""
    netlist = Path(netlist).resolve()
    d = netlist.parent
    cands = [d / f"{netlist.stem}_map.yaml", d / f"{netlist.stem}_rig_map.yaml"]
    cands += sorted(p for p in d.glob("*_map.yaml") if p not in cands)
    for c in cands:
        if not c.is_file():
            continue
        try:
            doc = _read_yaml(c)
        except HydrospiceError:
            continue
        if isinstance(doc, dict) and isinstance(doc.get("netlist"), str) and "map" in doc:
            if netlist_path(doc["netlist"], c.parent).resolve() == netlist:
                return c
    return None


def load_map_spec(path, spec=None, overrides: dict | None = None) -> MapSpec:
    """``path``: a map spec file (``netlist:`` + ``map:``), a rig netlist with a ``map:``
    block, or a rig netlist whose spec is found by :func:`find_map_spec`. ``spec``: a spec
    file to use for the netlist ``path`` instead."""
    path = Path(path)
    if spec is not None:
        sdoc = _read_yaml(Path(spec))
        if not isinstance(sdoc, dict) or "map" not in sdoc:
            raise MapError("a map spec has a map: section", file=str(spec))
        return MapSpec(str(path.resolve()), sdoc["map"] or {}, str(spec), False,
                       dict(overrides or {}))
    doc = _read_yaml(path)
    if not isinstance(doc, dict):
        raise MapError("expected a netlist or a map spec (a mapping)", file=str(path))
    if "map" in doc and "netlist" in doc:
        if not isinstance(doc["netlist"], str):
            raise MapError("netlist: must be a file name", file=str(path), item="netlist")
        nl = netlist_path(doc["netlist"], path.parent)
        if not nl.is_file():
            raise MapError(f"netlist {doc['netlist']!r} not found (relative to the spec's "
                           "folder)", file=str(path), item="netlist")
        extra = set(doc) - {"netlist", "map", "description", "name"}
        if extra:
            raise MapError(f"unknown key(s) {sorted(extra)} (a map spec has netlist:, map:, "
                           "description:)", file=str(path))
        return MapSpec(str(nl.resolve()), doc["map"] or {}, str(path), False,
                       dict(overrides or {}))
    if "map" in doc:
        return MapSpec(str(path.resolve()), doc["map"] or {}, str(path), True,
                       dict(overrides or {}))
    found = find_map_spec(path)
    if found is None:         # derived from the built circuit (analysis.rigderive)
        return MapSpec(str(path.resolve()), None, str(path), False, dict(overrides or {}))
    return load_map_spec(found, overrides=overrides)


def netlist_text(path: Path, embedded: bool = False, extra: dict | None = None) -> str:
    """The rig netlist's text as the rig builds it: its ``map:`` block blanked when the spec
    is embedded, and the ``extra`` components ({name: mapping}) added at the end of its
    ``components:`` block, one flow-style line each - as if a user had written them there.
    The lines of the file keep their numbers, so messages point into it."""
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise MapError(f"cannot read the rig netlist ({e.strerror})", file=str(path)) from None
    if not embedded and not extra:
        return text
    try:
        root = yaml.compose(text)
    except yaml.YAMLError:
        return text                       # the netlist loader reports it, with its mark
    if not isinstance(root, yaml.MappingNode):
        return text
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines[-1] += "\n"
    comps = None
    for k, v in root.value:
        if k.value == "map" and embedded:
            a = k.start_mark.line
            b = v.end_mark.line if v.end_mark.column > 0 else v.end_mark.line - 1
            for i in range(a, min(b, len(lines) - 1) + 1):
                lines[i] = "\n"
        if k.value == "components":
            comps = v
    if not extra:
        return "".join(lines)
    if not isinstance(comps, yaml.MappingNode) or comps.flow_style or not comps.value:
        raise MapError("components can be added only to a block-style components: mapping",
                       file=str(path), item="components")
    for name in extra:
        if any(k.value == name for k, _ in comps.value):
            raise MapError(f"the rig already has a component {name!r}", file=str(path),
                           item="components")
    indent = " " * comps.value[0][0].start_mark.column
    end = comps.end_mark.line + (1 if comps.end_mark.column > 0 else 0)
    new = [f"{indent}{name}: {json.dumps(spec)}\n" for name, spec in extra.items()]
    return "".join(lines[:end] + new + lines[end:])


# ====================================================================== the rig
_UNIT_OF_MEAN = {"kg": "kg/s", "N*m*s": "N*m", "J": "W", "m^3": "m^3/s", "Pa*s": "Pa",
                 "rad": "rad/s", "m": "m/s", "N*s": "N"}


def _display(unit_si: str):
    """SI unit of a mean -> (factor, display unit, is a mass flow to divide by rho)."""
    if unit_si == "kg/s":
        return 6e4, "L/min", True
    table = {"m^3/s": (6e4, "L/min"), "Pa": (1e-5, "bar"), "rad/s": (30 / math.pi, "rpm"),
             "W": (1e-3, "kW"), "m^3": (1e6, "cm^3")}
    f, u = table.get(unit_si, (1.0, unit_si or "1"))
    return f, u, False

