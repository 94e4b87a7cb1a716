"""Operating maps of a pump or motor on its test rig: speed x pressure x displacement.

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
mass flow, Q_th, M_th, dp Q_th for a power, dp for a pressure (``Rig.scales``; ``floor``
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
the machine (``solver.integrate.make_integrator``'s on-disk cache): the SH7V55-like rig's
spec uses it. A point that does not converge in ``max_periods``, or whose integration
fails, is recorded with ``converged = False``, its periods and the error: it is flagged in
the table, masked (NaN) in the dataset and the plots, never silently kept, and it never
warm-starts a neighbour. Each record also carries the point's wall and CPU seconds
(``wall``, ``cpu``: the latter is the honest figure on a shared machine) and solver steps.

Work plan. The grid's points are cut into chains along the speed axis (all speeds of one
pressure and displacement, increasing); the first point of a chain starts from the model's
start values, each next one from the periodic state of the one before. The chains do not
depend on the number of workers, so a map is the same serial, on all cores or on a Dask
cluster (to round-off: every point's inputs are fixed). Each finished point is appended at
once to ``checkpoint-KEY.jsonl`` in the output folder (KEY: a hash of the spec without its
grid, the overrides and the built model's parameters and names); a rerun skips the points
found there and continues their chains from the stored states, so an interrupted map
resumes, and a larger grid reuses a smaller one.

A task is one point: when a point comes back, the next point of its chain is submitted with
that point's periodic state, so up to one task per chain is in flight and every finished
point reaches the checkpoint (and the progress bar: points done, failed, time left) at once.
The checkpoint is locked while a map writes it (a second map on it is refused).

Executors (one code path, ``concurrent.futures.Executor.submit``). ``workers=1``: in this
process (:class:`InlineExecutor`). ``workers=N`` (default: all cores, at most one per chain):
a ``ProcessPoolExecutor`` (spawned processes) whose initializer builds the model once per
worker and loads its integrator from the on-disk cache (or compiles it once); a worker ends
by itself when the map process is killed outright (it watches its parent). (Not pickled
from the parent: CasADi's unpickled output function gives another expression graph for the
integrated means, so another compiled integrator, and pool and inline runs would no longer
be bit-identical.) ``scheduler=ADDR``: a ``dask.distributed.Client`` (its
``get_executor()``); the model is built once on every worker (``client.run``) - the netlist
path must be readable there, and use one thread per worker process (SUNDIALS' messages are
captured through file descriptor 2, which threads would share). Any executor can be passed
as ``executor``.

Outputs (``MapResult.save``): ``map.csv`` and ``map.parquet`` (tidy: one row per operating
point, one column per quantity, ``name [unit]`` headers as in ``Result.to_frame``; the
Parquet schema also holds ``{"units": ...}``), ``map.nc`` (xarray, dims displacement x dp x
n, plus ``angle`` for the last period's torque and flow traces; units in attrs; netCDF3 via
scipy) and ``map_summary.json``. Plots: ``analysis.map_plots``.
"""
from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import math
import os
import re
import threading
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hydrospice.ports.errors import HydrospiceError

__all__ = ["SEED_SPEEDS_RPM", "SEED_DP_BAR", "SEED_DISPLACEMENTS", "Grid", "MapSpec",
           "load_map_spec", "find_map_spec", "Rig", "MapResult", "run_map", "InlineExecutor",
           "solve_chain_serial"]

#: the seed's operating grid (Fig. 17/18): speeds, pressure differences, displacements
SEED_SPEEDS_RPM = (250.0, 500.0, 750.0, 1000.0, 1500.0, 2000.0)
SEED_DP_BAR = (25.0, 50.0, 100.0, 150.0, 200.0, 225.0)
SEED_DISPLACEMENTS = (0.25, 0.5, 0.75, 1.0)

MAP_KEYS = ("mode", "speed", "p_high", "p_low", "p_low_value", "displacement", "follow",
            "set", "V_g", "rho", "outputs", "losses", "loss_scope", "ripple", "grid",
            "periodic")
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
    import difflib
    c = difflib.get_close_matches(name, list(names), n=3)
    return f"; did you mean {', '.join(c)}?" if c else ""


# ====================================================================== grid
def _q(value, unit_si, display_factor):
    """A grid value: a number in the display unit, or a quantity string ("1500 rpm")."""
    from hydrospice.ports.units import parse_quantity
    if isinstance(value, str):
        s = value.strip()
        if s.endswith("%"):
            return float(s[:-1]) / 100.0
        try:
            return float(s)
        except ValueError:
            v = parse_quantity(s, unit_si) * display_factor
            return float(f"{v:.12g}")        # "100 bar" is 100, not 100.00000000000001
    return float(value)


@dataclass(frozen=True)
class Grid:
    """The map's axes in display units: speeds (rpm), pressure differences (bar),
    displacement fractions (1 = full)."""
    speed: tuple = SEED_SPEEDS_RPM
    dp: tuple = SEED_DP_BAR
    displacement: tuple = (1.0,)

    def __post_init__(self):
        for nm in ("speed", "dp", "displacement"):
            v = tuple(sorted({float(x) for x in getattr(self, nm)}))
            if not v:
                raise MapError(f"grid {nm}: no values")
            if any(not math.isfinite(x) or x <= 0 for x in v):
                raise MapError(f"grid {nm}: values must be positive, got {v}")
            object.__setattr__(self, nm, v)
        if any(x > 1.0 + 1e-12 for x in self.displacement):
            raise MapError(f"grid displacement: fractions of the full displacement are at most "
                           f"1 (100 %), got {self.displacement}")

    @property
    def shape(self):
        return len(self.displacement), len(self.dp), len(self.speed)

    @property
    def size(self):
        return int(np.prod(self.shape))

    @classmethod
    def seed(cls, displacement_supported=True):
        return cls(SEED_SPEEDS_RPM, SEED_DP_BAR,
                   SEED_DISPLACEMENTS if displacement_supported else (1.0,))

    @classmethod
    def parse(cls, spec, default: "Grid | None" = None) -> "Grid":
        """A grid from a dict ({speed, dp, displacement}), a YAML/JSON file, ``"seed"`` or a
        string ``"n=250,500,1000;dp=25,100 bar;x=50%,100%"`` (ranges ``a:b:k`` are k values
        from a to b). Missing axes come from ``default``."""
        default = default or cls()
        if spec is None:
            return default
        if isinstance(spec, Grid):
            return spec
        if isinstance(spec, (str, Path)) and str(spec).strip() == "seed":
            return cls(SEED_SPEEDS_RPM, SEED_DP_BAR, SEED_DISPLACEMENTS)
        if isinstance(spec, (str, Path)) and os.path.isfile(str(spec)):
            import yaml
            spec = yaml.safe_load(Path(spec).read_text())
            if isinstance(spec, dict) and "grid" in spec:
                spec = spec["grid"]
        if isinstance(spec, str):
            d = {}
            for part in re.split(r"[;\s]+(?=[A-Za-z_]+\s*=)", spec.strip()):
                if not part.strip():
                    continue
                if "=" not in part:
                    raise MapError(f"grid: expected AXIS=V1,V2,... got {part!r}")
                k, v = part.split("=", 1)
                vals = []
                for item in v.split(","):
                    item = item.strip()
                    if not item:
                        continue
                    m = re.fullmatch(r"([^:]+):([^:]+):(\d+)", item)
                    vals += list(np.linspace(float(m[1]), float(m[2]), int(m[3]))) if m \
                        else [item]
                d[k.strip()] = vals
            spec = d
        if not isinstance(spec, dict):
            raise MapError(f"grid: expected a mapping {{speed, dp, displacement}}, got {spec!r}")
        alias = {"n": "speed", "speed": "speed", "rpm": "speed", "dp": "dp", "p": "dp",
                 "x": "displacement", "disp": "displacement", "displacement": "displacement"}
        out = {"speed": default.speed, "dp": default.dp, "displacement": default.displacement}
        for k, v in spec.items():
            if k not in alias:
                raise MapError(f"grid: unknown axis {k!r} (speed|n, dp, displacement|x)")
            if not isinstance(v, (list, tuple)):
                v = [v]
            a = alias[k]
            if a == "speed":
                out[a] = [_q(x, "rad/s", 30 / math.pi) for x in v]
            elif a == "dp":
                out[a] = [_q(x, "Pa", 1e-5) for x in v]
            else:
                out[a] = [_q(x, "1", 1.0) for x in v]
        return cls(**out)

    def points(self):
        """Every point, in chain order: displacement, dp, then increasing speed."""
        return [pt for ch in self.chains() for pt in ch]

    def chains(self):
        """Lists of points along the speed axis (warm starts run along a chain)."""
        out = []
        for ix, x in enumerate(self.displacement):
            for idp, dp in enumerate(self.dp):
                out.append([Point(n, dp, x, (ix, idp, i_n)) for i_n, n in enumerate(self.speed)])
        return out

    def to_dict(self):
        return {"speed": list(self.speed), "dp": list(self.dp),
                "displacement": list(self.displacement)}


@dataclass(frozen=True)
class Point:
    n: float                 # rpm
    dp: float                # bar
    x: float                 # displacement fraction
    index: tuple = ()        # (i_displacement, i_dp, i_speed) in the grid

    @property
    def key(self) -> str:
        return f"n={self.n:.12g}|dp={self.dp:.12g}|x={self.x:.12g}"

    def to_dict(self):
        return {"n": self.n, "dp": self.dp, "x": self.x}


# ====================================================================== spec
@dataclass
class MapSpec:
    """A rig: the netlist and the ``map:`` section, raw (checked by :class:`Rig`)."""
    netlist: str                         # absolute path of the rig netlist
    map: dict                            # the map: section
    file: str                            # where the spec was written
    embedded: bool = False               # map: inside the netlist (removed before loading)
    overrides: dict = field(default_factory=dict)   # --set, after the spec's set:

    def payload(self) -> dict:
        """What a worker needs to build the same rig (plain, picklable)."""
        return {"netlist": self.netlist, "map": self.map, "file": self.file,
                "embedded": self.embedded, "overrides": dict(self.overrides)}

    @classmethod
    def from_payload(cls, d: dict) -> "MapSpec":
        return cls(d["netlist"], d["map"], d["file"], d["embedded"], dict(d["overrides"]))


def _read_yaml(path: Path):
    import yaml
    try:
        text = path.read_text()
    except OSError as e:
        raise MapError(f"cannot read the map spec ({e.strerror})", file=str(path)) from None
    try:
        return text, yaml.safe_load(text)
    except yaml.YAMLError as e:
        m = getattr(e, "problem_mark", None)
        raise MapError(f"YAML error: {getattr(e, 'problem', e)}", file=str(path),
                       line=m.line + 1 if m else None) from None


def _resolve_netlist(ref: str, base: Path) -> Path:
    from hydrospice.solver.netlist import BUILTIN_PREFIX, _builtin_dir
    if ref.startswith(BUILTIN_PREFIX):
        return _builtin_dir() / ref[len(BUILTIN_PREFIX):]
    p = Path(os.path.expanduser(ref))
    return p if p.is_absolute() else base / p


def find_map_spec(netlist) -> Path | None:
    """The map spec of a rig netlist that has no ``map:`` block: ``STEM_map.yaml``,
    ``STEM_rig_map.yaml`` or any ``*_map.yaml`` beside it whose ``netlist:`` is this file."""
    import yaml
    netlist = Path(netlist).resolve()
    d = netlist.parent
    cands = [d / f"{netlist.stem}_map.yaml", d / f"{netlist.stem}_rig_map.yaml"]
    cands += sorted(p for p in d.glob("*_map.yaml") if p not in cands)
    for c in cands:
        if not c.is_file():
            continue
        try:
            doc = yaml.safe_load(c.read_text())
        except Exception:
            continue
        if isinstance(doc, dict) and isinstance(doc.get("netlist"), str) and "map" in doc:
            if _resolve_netlist(doc["netlist"], c.parent).resolve() == netlist:
                return c
    return None


def load_map_spec(path, spec=None, overrides: dict | None = None) -> MapSpec:
    """``path``: a map spec file (``netlist:`` + ``map:``), a rig netlist with a ``map:``
    block, or a rig netlist whose spec is found by :func:`find_map_spec`. ``spec``: a spec
    file to use for the netlist ``path`` instead."""
    path = Path(path)
    if spec is not None:
        _, sdoc = _read_yaml(Path(spec))
        if not isinstance(sdoc, dict) or "map" not in sdoc:
            raise MapError("a map spec has a map: section", file=str(spec))
        return MapSpec(str(path.resolve()), sdoc["map"] or {}, str(spec), False,
                       dict(overrides or {}))
    _, doc = _read_yaml(path)
    if not isinstance(doc, dict):
        raise MapError("expected a netlist or a map spec (a mapping)", file=str(path))
    if "map" in doc and "netlist" in doc:
        if not isinstance(doc["netlist"], str):
            raise MapError("netlist: must be a file name", file=str(path), item="netlist")
        nl = _resolve_netlist(doc["netlist"], path.parent)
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
    if found is None:
        raise MapError("no map spec for this rig: add a map: block or a file "
                       f"{path.stem}_map.yaml beside it (netlist: {path.name}, map: {{speed: "
                       "..., p_high: ..., outputs: {Q_high: ..., torque: ...}}}); see "
                       "hydrospice.analysis.maps", file=str(path))
    return load_map_spec(found, overrides=overrides)


def _netlist_text_without_map(path: Path) -> str:
    """The netlist's text with its ``map:`` block blanked (line numbers kept)."""
    import yaml
    text = path.read_text()
    root = yaml.compose(text)
    lines = text.splitlines(keepends=True)
    for k, v in root.value:
        if k.value == "map":
            a = k.start_mark.line
            b = v.end_mark.line if v.end_mark.column > 0 else v.end_mark.line - 1
            for i in range(a, min(b, len(lines) - 1) + 1):
                lines[i] = "\n"
    return "".join(lines)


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


class Rig:
    """A map spec checked against its built model: parameters of a point, outputs to
    average, the period, and the derived quantities (efficiencies, losses, ripple)."""

    def __init__(self, spec: MapSpec, model=None):
        self.spec = spec
        s = spec.map
        if not isinstance(s, dict):
            raise self.err("map: must be a mapping")
        for k in s:
            if k not in MAP_KEYS:
                raise self.err(f"unknown key {k!r}" + _closest(k, MAP_KEYS))
        self.model = model if model is not None else self._build()
        m = self.model
        self.names = set(m.param_names)
        self.mode = s.get("mode", "motor")
        if self.mode not in ("pump", "motor"):
            raise self.err(f"mode: pump or motor, got {self.mode!r}", "mode")
        self.speed = self._params("speed", required=True)
        self.p_high = self._params("p_high", required=True)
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
            self.p_low_fixed = float(m.param_values[m.param_index(self.p_low[0])]) \
                if self.p_low else 0.0
        d = s.get("displacement")
        self.disp = None
        if d is not None:
            if isinstance(d, str) or isinstance(d, list):
                d = {"param": d}
            if not isinstance(d, dict) or "param" not in d:
                raise self.err("displacement: {param: NAME, law: sin|linear, max: VALUE}",
                               "displacement")
            names = self._param_list(d["param"], "displacement.param")
            law = d.get("law", "sin")
            if law not in ("sin", "linear"):
                raise self.err(f"law: sin or linear, got {law!r}", "displacement.law")
            mx = self._quantity(d["max"], "rad" if law == "sin" else "1", "displacement.max") \
                if "max" in d else float(m.param_values[m.param_index(names[0])])
            self.disp = {"params": names, "law": law, "max": mx}
        fol = s.get("follow") or {}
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
        self.rho_name = s.get("rho", "fluid.rho0")
        self._setup_outputs()
        self._setup_vg()
        self.periodic = dict(PERIODIC_DEFAULTS)
        per = s.get("periodic") or {}
        for k, v in per.items():
            if k not in PERIODIC_DEFAULTS:
                raise self.err(f"periodic: unknown setting {k!r}" + _closest(k, PERIODIC_DEFAULTS),
                               "periodic")
            self.periodic[k] = v
        if self.periodic["period"] not in ("revolution", "pitch"):
            raise self.err("periodic.period: revolution or pitch", "periodic")
        if self.periodic["means"] not in ("quadrature", "grid"):
            raise self.err("periodic.means: quadrature or grid", "periodic")
        if self.periodic["jit"] is None:
            self.periodic["jit"] = bool(m.flat.circuit.simulation.get("jit", False))
        for k in ("tol", "rtol", "atol", "floor", "settle"):
            self.periodic[k] = float(self.periodic[k])
        for k in ("n_per_period", "max_periods", "min_periods", "max_num_steps"):
            self.periodic[k] = int(self.periodic[k])
        self.default_grid = Grid.parse(s.get("grid"), Grid.seed(self.disp is not None))
        self.key = self._key()
        self._runner = None

    # ------------------------------------------------------------------ helpers
    def err(self, msg, item=None):
        return MapError(msg, file=self.spec.file, component="map", item=item)

    def _build(self):
        import hydrospice.library  # noqa: F401
        from hydrospice.solver import build
        from hydrospice.solver.netlist import load_netlist, load_netlist_text
        ov = dict((self.spec.map or {}).get("set") or {})
        ov.update(self.spec.overrides)
        nl = Path(self.spec.netlist)
        if self.spec.embedded:
            c = load_netlist_text(_netlist_text_without_map(nl), file=str(nl), overrides=ov)
        else:
            c = load_netlist(nl, overrides=ov)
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
        from hydrospice.ports.units import parse_quantity
        try:
            return parse_quantity(v, unit)
        except HydrospiceError as e:
            raise self.err(e.message, item) from None

    def _source(self, src, item):
        """'[-]name' -> (name, sign, is_quad, SI unit of the mean)."""
        m = self.model
        if isinstance(src, dict):
            src = src.get("of")
        if not isinstance(src, str) or not src.strip():
            raise self.err("expected a quadrature or output name", item)
        src = src.strip()
        sign = 1.0
        if src.startswith("-"):
            sign, src = -1.0, src[1:].strip()
        if src in m.quad_names:
            u = m.quad_units[m.quad_names.index(src)]
            return src, sign, True, _UNIT_OF_MEAN.get(u, f"{u}/s")
        if src in m.value_names:
            return src, sign, False, m.value_units[m.value_names.index(src)]
        vec = [n for n in m.quad_names + m.value_names if n.startswith(src + "[")]
        hint = f"; it is a vector: name one element such as {vec[0]}" if vec else \
            _closest(src, m.quad_names + m.value_names)
        raise self.err(f"no quadrature or output {src!r} in the model" + hint, item)

    def _setup_outputs(self):
        m = self.model
        s = self.spec.map
        outs = s.get("outputs") or {}
        if not isinstance(outs, dict):
            raise self.err("outputs: {name: quadrature or output}", "outputs")
        for r in ("Q_high", "torque"):
            if r not in outs:
                raise self.err(f"outputs: needs {r} (for the efficiencies)", "outputs")
        self.outputs = {}                # name -> (model name, sign, is_quad, SI unit)
        for k, v in outs.items():
            if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", str(k)):
                raise self.err(f"output name {k!r} must be an identifier", "outputs")
            self.outputs[k] = self._source(v, f"outputs.{k}")
        # losses: name -> list of (model name, is_quad, SI unit) summed
        used = {v[0] for v in self.outputs.values()}
        scope = s.get("loss_scope")
        if scope is None:
            scope = self.outputs["Q_high"][0].split(".")[0] + "." \
                if "." in self.outputs["Q_high"][0] else ""
        self.loss_scope = scope
        lo = s.get("losses", "auto")
        self.losses = {}
        if lo in ("auto", True, None):
            groups: dict[str, list] = {}
            for n in m.quad_names:
                base = re.sub(r"\[\d+\]$", "", n)
                if n in used or not base.startswith(scope) or not LOSS_QUAD.search(
                        base[len(scope):]):
                    continue
                groups.setdefault(("q", base), []).append(n)
            outputs = {o.name for o in m.flat.outputs}
            covered = {b.rsplit(".", 1)[0] for (_, b) in groups}
            for n in m.value_names:
                base = re.sub(r"\[\d+\]$", "", n)
                last = base.rsplit(".", 1)[-1]
                comp = base.rsplit(".", 1)[0]
                if base not in outputs or n in used or not base.startswith(scope) or \
                        not LOSS_OUTPUT.search(last) or comp in covered:
                    continue
                groups.setdefault(("v", base), []).append(n)
            for (kind, base), members in groups.items():
                src = []
                for x in members:
                    name, _, q, u = self._source(x, "losses")
                    src.append((name, q, u))
                self.losses[self._loss_name(base, src[0][2])] = src
        elif lo in (False, "none"):
            pass
        elif isinstance(lo, dict):
            for k, v in lo.items():
                vs = v if isinstance(v, list) else [v]
                self.losses[str(k)] = [(a, q, u) for a, sgn, q, u in
                                       (self._source(x, f"losses.{k}") for x in vs)]
        else:
            raise self.err("losses: auto, none or {name: quadrature or output}", "losses")
        rp = s.get("ripple") or {}
        if not isinstance(rp, dict) or set(rp) - {"torque", "flow"}:
            raise self.err("ripple: {torque: OUTPUT, flow: OUTPUT}", "ripple")
        self.ripple = {}
        for k, v in rp.items():
            name, sign, q, u = self._source(v, f"ripple.{k}")
            if q:
                raise self.err(f"ripple.{k}: an instantaneous output, not a quadrature", "ripple")
            self.ripple[k] = (name, sign, q, u)
        needs_rho = any(v[3] == "kg/s" for v in self.outputs.values()) or any(
            u == "kg/s" for L in self.losses.values() for (_, _, u) in L) or any(
            v[3] == "kg/s" for v in self.ripple.values())
        if needs_rho and self.rho_name not in self.names:
            raise self.err(f"mass flows need the density parameter rho: (default fluid.rho0, "
                           f"not in the model)" + _closest(self.rho_name, self.names), "rho")
        names = [v[0] for v in self.outputs.values()]
        names += [a for L in self.losses.values() for (a, _, _) in L]
        names += [v[0] for v in self.ripple.values()]
        self.averaged = list(dict.fromkeys(names))

    def _loss_name(self, base, unit):
        f, du, _ = _display(unit)
        prefix = {"L/min": "Q_loss_", "N*m": "M_loss_", "kW": "P_loss_"}.get(du, "loss_")
        rest = base[len(self.loss_scope):]
        comp, var = (rest.rsplit(".", 1) + [""])[:2] if "." in rest else (rest, "")
        plain = {"Q_loss_": ("mass", "m", "Q"), "P_loss_": ("P_loss",)}.get(prefix, ())
        nm = prefix + comp.replace(".", "_") + ("" if var in plain or not var else "_" + var)
        nm = re.sub(r"[^A-Za-z0-9_]", "_", nm)
        k, i = nm, 2
        while k in self.losses:
            k, i = f"{nm}_{i}", i + 1
        return k

    def _setup_vg(self):
        m = self.model
        vg = self.spec.map.get("V_g", "auto")
        self.vg_fixed = None
        self.vg_comp = None
        comps = m.flat.circuit.components
        if isinstance(vg, dict):
            c = vg.get("chambers")
            if c not in comps:
                raise self.err(f"V_g: no component {c!r}" + _closest(str(c), comps), "V_g")
            self.vg_comp = c
        elif vg == "auto":
            cands = [n for n, c in comps.items() if f"{n}.D_pi" in self.names and
                     f"{n}.R_A" in self.names and "n_p" in getattr(c.instance, "values", {})]
            if len(cands) != 1:
                raise self.err("V_g: auto needs exactly one chamber-set component (parameters "
                               f"D_pi, R_A and n_p), found {cands or 'none'}; give V_g: "
                               "{chambers: NAME} or V_g: 61 cm^3", "V_g")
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

    def V_g(self, p, point) -> float:
        """Geometric displacement at a point (m^3/rev)."""
        from hydrospice.library.laws import geometric_displacement
        m = self.model
        if self.vg_fixed is not None:
            return self.vg_fixed * point.x
        c = self.vg_comp
        D = p[m.param_index(f"{c}.D_pi")]
        R = p[m.param_index(f"{c}.R_A")]
        if self.beta_name:
            return float(geometric_displacement(self.n_p, D, R, p[m.param_index(self.beta_name)]))
        # a chamber set whose angle is an input signal: the full displacement at the angle
        # given by displacement.max (law sin), scaled by the fraction
        if self.disp is None or self.disp["law"] != "sin":
            raise self.err("V_g: the chamber set has no beta parameter; give V_g: VALUE", "V_g")
        return float(geometric_displacement(self.n_p, D, R, self.disp["max"])) * point.x

    def _key(self) -> str:
        m = self.model
        spec = {k: v for k, v in self.spec.map.items() if k != "grid"}
        blob = json.dumps({"format": MAP_FORMAT, "spec": spec, "overrides": self.spec.overrides,
                           "periodic": self.periodic, "params": m.param_names,
                           "values": [float(v) for v in m.param_values],
                           "names": m.value_names + m.quad_names, "states": len(m.x),
                           "alg": len(m.z), "circuit": m.flat.circuit.name},
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    # ------------------------------------------------------------------ points
    def check_grid(self, grid: Grid):
        if self.disp is None and grid.displacement != (1.0,):
            raise self.err(f"this rig has a fixed displacement (no displacement: in its map "
                           f"spec); the grid asks for {grid.displacement}", "displacement")

    def axes(self, point: Point) -> dict:
        """The axes' values in SI: speed (rad/s), p_high, p_low, dp (Pa), displacement
        (the parameter's value)."""
        w = point.n * math.pi / 30
        dp = point.dp * 1e5
        ax = {"speed": w, "p_low": self.p_low_fixed, "p_high": self.p_low_fixed + dp, "dp": dp}
        if self.disp is not None:
            mx = self.disp["max"]
            ax["displacement"] = math.asin(min(1.0, point.x) * math.sin(mx)) \
                if self.disp["law"] == "sin" else point.x * mx
        return ax

    def overrides(self, point: Point) -> dict:
        ax = self.axes(point)
        ov = {}
        for n in self.speed:
            ov[n] = ax["speed"]
        for n in self.p_low:
            ov[n] = ax["p_low"]
        for n in self.p_high:
            ov[n] = ax["p_high"]
        if self.disp is not None:
            for n in self.disp["params"]:
                ov[n] = ax["displacement"]
        for n, a in self.follow.items():
            ov[n] = ax[a]
        return ov

    def params(self, point: Point) -> np.ndarray:
        return self.model.params(self.overrides(point))

    def period(self, point: Point) -> float:
        T = 60.0 / point.n
        if self.periodic["period"] == "pitch":
            if not self.n_p:
                raise self.err("periodic.period: pitch needs the number of pistons (a "
                               "chamber-set component)", "periodic")
            T /= self.n_p
        return T

    def runner(self):
        if self._runner is None:
            from hydrospice.analysis.periodic import PeriodicRunner
            pp = self.periodic
            quad = [n for n in self.averaged if n not in self.model.quad_names] \
                if pp["means"] == "quadrature" else []
            self._runner = PeriodicRunner(
                self.model, n_per_period=pp["n_per_period"],
                settings={"rtol": pp["rtol"], "atol": pp["atol"], "jit": pp["jit"],
                          "max_num_steps": pp["max_num_steps"],
                          "quad_err_con": bool(pp["quad_err_con"])}, quad_outputs=quad)
        return self._runner

    def scales(self, point: Point, p=None) -> dict:
        """Absolute floors of the convergence test per averaged output: ``floor`` (default
        0.01) times the point's theoretical flow (mass flows: times rho), torque, power
        (dp Q_th) or pressure difference, by the output's unit; 0 for anything else. A mean
        near zero (the torque of a motor at part displacement and low pressure, where
        friction eats the theoretical torque) then converges to tol * floor of the
        theoretical value instead of chasing the integration noise relative to ~0."""
        from hydrospice.library.bentaxis import efficiency as eff
        m = self.model
        p = self.params(point) if p is None else p
        f = self.periodic["floor"]
        if not f:
            return {}
        ax = self.axes(point)
        V_g = self.V_g(p, point)
        Q_th = abs(float(eff.theoretical_flow(V_g, ax["speed"])))
        M_th = abs(float(eff.theoretical_torque(V_g, ax["dp"])))
        rho = float(p[m.param_index(self.rho_name)]) if self.rho_name in self.names else 1.0
        by_unit = {"kg/s": rho * Q_th, "m^3/s": Q_th, "N*m": M_th, "W": ax["dp"] * Q_th,
                   "Pa": ax["dp"]}
        units = {}
        for name, _, _, u in list(self.outputs.values()) + list(self.ripple.values()):
            units[name] = u
        for L in self.losses.values():
            for name, _, u in L:
                units[name] = u
        return {n: f * by_unit.get(units.get(n), 0.0) for n in self.averaged}

    def run_periodic(self, point: Point, xs0=None, zs0=None):
        """(PeriodicResult, p) of one point: PeriodicRunner.run with the spec's settings."""
        pp = self.periodic
        p = self.params(point)
        r = self.runner().run(self.period(point), self.averaged, p=p, xs0=xs0, zs0=zs0,
                              tol=pp["tol"], max_periods=pp["max_periods"],
                              min_periods=pp["min_periods"], scales=self.scales(point, p),
                              traces=[v[0] for v in self.ripple.values()],
                              settle=pp["settle"])
        return r, p

    # ------------------------------------------------------------------ results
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

    def evaluate(self, point: Point, p, res) -> tuple[dict, dict]:
        """(values in display units, traces of the last period) from a PeriodicResult."""
        from hydrospice.library.bentaxis import efficiency as eff
        m = self.model
        rho = float(p[m.param_index(self.rho_name)]) if self.rho_name in self.names else None
        avg = res.averages

        def si(name, sign, unit):
            v = sign * avg[name]
            return v / rho if unit == "kg/s" else v

        def disp(v, unit):
            f, _, _ = _display(unit)
            return v * f

        out = {}
        SI = {}
        for k, (name, sign, q, u) in self.outputs.items():
            SI[k] = si(name, sign, u)
            out[k] = disp(SI[k], u)
        for k, L in self.losses.items():
            out[k] = disp(sum(si(a, 1.0, uu) for a, _, uu in L), L[0][2])
        ax = self.axes(point)
        out["p_high"] = ax["p_high"] * 1e-5
        out["p_low"] = ax["p_low"] * 1e-5
        if "p_high_port" in SI and "p_low_port" in SI:
            dp = SI["p_high_port"] - SI["p_low_port"]
        else:
            dp = ax["dp"]
        w = ax["speed"]
        V_g = self.V_g(p, point)
        Q_hp, M = SI["Q_high"], SI["torque"]
        Q_dr = SI.get("Q_drain")
        e = eff.efficiencies(self.mode, Q_hp, M, w, dp, V_g, Q_dr=Q_dr)
        out.update({"dp_eff": dp * 1e-5, "V_g": V_g * 1e6,
                    "Q_th": float(eff.theoretical_flow(V_g, w)) * 6e4,
                    "M_th": float(eff.theoretical_torque(V_g, dp))})
        out.update({k: float(v) for k, v in e.items()})
        P_hyd, P_mech = abs(dp * Q_hp), abs(M * w)
        out.update({"P_hyd": P_hyd * 1e-3, "P_mech": P_mech * 1e-3,
                    "P_loss": abs(P_hyd - P_mech) * 1e-3})
        traces = {}
        for k, (name, sign, q, u) in self.ripple.items():
            y = sign * np.asarray(res.values[name], float)
            mean = sign * avg[name]
            out[f"{k}_ripple"] = float((y.max() - y.min()) / abs(mean)) if mean else float("nan")
            if u == "kg/s":
                y = y / rho
            traces[f"{k}_trace"] = (y * _display(u)[0]).tolist()
        return out, traces

    def solve(self, point: Point, start: dict | None = None) -> dict:
        """One operating point from ``start`` ({xs, zs} or None: the model's start values):
        a checkpoint record."""
        t0 = _time.perf_counter()
        c0 = _time.process_time()
        began = _time.time()
        xs0 = np.asarray(start["xs"], float) if start else None
        zs0 = np.asarray(start["zs"], float) if start and start.get("zs") is not None else None
        rec = {"spec_key": self.key, "key": point.key, **point.to_dict(),
               "start": start.get("from", "warm") if start else "cold", "pid": os.getpid()}
        try:
            res, p = self.run_periodic(point, xs0, zs0)
            values, traces = self.evaluate(point, p, res)
            rec.update(converged=bool(res.converged), periods=int(res.periods), error=None,
                       values=values, traces=traces,
                       raw={k: float(v) for k, v in res.averages.items()},
                       xs_end=[float(v) for v in res.xs_end],
                       zs_end=[float(v) for v in res.zs_end], steps=int(res.steps),
                       settle=float(res.settle))
            if not all(np.isfinite(v) for v in values.values()):
                rec["converged"] = False
                rec["error"] = "non-finite results"
        except HydrospiceError as e:
            rec.update(converged=False, periods=0, error=str(e), values={}, traces={}, raw={},
                       xs_end=None, zs_end=None)
        rec["wall"] = _time.perf_counter() - t0
        rec["cpu"] = _time.process_time() - c0      # this process's CPU seconds (load-proof)
        rec["began"] = began                  # epoch seconds (a timeline of the workers)
        return rec


# ====================================================================== workers
_RIGS: dict[str, list] = {}      # spec payload -> rigs free for use in this process
_RIGS_LOCK = threading.Lock()


def _payload_key(payload: dict) -> str:
    return json.dumps(payload, sort_keys=True, default=str)


def _checkout(payload: dict) -> Rig:
    """A rig of this spec for the calling thread: built once per worker process (a thread
    that finds every built rig in use builds another - a CasADi integrator is not shared
    between threads)."""
    k = _payload_key(payload)
    with _RIGS_LOCK:
        free = _RIGS.setdefault(k, [])
        if free:
            return free.pop()
    rig = Rig(MapSpec.from_payload(payload))
    rig.runner()                          # compile the integrator now (jit: once per worker)
    return rig


def _release(payload: dict, rig: Rig):
    with _RIGS_LOCK:
        _RIGS.setdefault(_payload_key(payload), []).append(rig)


_WATCHING = []


def _watch_parent(period=1.0):
    """A worker whose map process was killed outright (SIGKILL, no clean-up) ends itself
    instead of waiting for tasks forever: a daemon thread checks the parent process."""
    if _WATCHING:
        return
    ppid = os.getppid()

    def watch():
        while True:
            _time.sleep(period)
            if os.getppid() != ppid:
                os._exit(3)
    t = threading.Thread(target=watch, daemon=True, name="hydrospice-parent-watch")
    t.start()
    _WATCHING.append(t)


def _init_worker(payload: dict):
    """Worker initializer: build the model once; Ctrl-C is the parent's; the worker ends
    when its parent is gone."""
    import signal
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except (ValueError, OSError):        # not the main thread (dask)
        pass
    _watch_parent()
    _release(payload, _checkout(payload))


def _solve_point(payload: dict, point: dict, start: dict | None) -> dict:
    """The task: one point of a chain, on a worker."""
    rig = _checkout(payload)
    try:
        return rig.solve(Point(point["n"], point["dp"], point["x"]), start)
    finally:
        _release(payload, rig)


class InlineExecutor(cf.Executor):
    """Runs each task at submit, in this process (workers=1): the same code path."""

    def submit(self, fn, /, *args, **kwargs):
        f = cf.Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as e:       # noqa: BLE001  (KeyboardInterrupt goes to the caller)
            if isinstance(e, KeyboardInterrupt):
                raise
            f.set_exception(e)
        return f


# ====================================================================== results
@dataclass
class MapResult:
    rig_name: str
    grid: Grid
    units: dict
    trace_units: dict
    records: dict                         # point key -> record
    stats: dict = field(default_factory=dict)
    mode: str = "motor"
    n_per_period: int = 360
    period: str = "revolution"

    def record(self, point: Point):
        return self.records.get(point.key)

    @property
    def failed(self):
        return [r for r in self.records.values() if not r.get("converged")]

    def table(self):
        """Tidy table: one row per point, ``name [unit]`` columns (units also in
        ``df.attrs["units"]``)."""
        import pandas as pd
        value_cols = [k for k in self.units if k not in ("n", "dp", "displacement", "converged",
                                                          "periods", "wall", "start", "error")]
        rows = []
        for pt in self.grid.points():
            r = self.records.get(pt.key)
            row = {"n": pt.n, "dp": pt.dp, "displacement": pt.x}
            if r is None:
                row.update(converged=False, periods=0, error="not computed", start="",
                           wall=float("nan"))
            else:
                row.update(converged=bool(r["converged"]), periods=int(r["periods"]),
                           error=r.get("error") or "", start=r.get("start", ""),
                           wall=float(r.get("wall", float("nan"))))
                for k in value_cols:
                    row[k] = float(r["values"].get(k, float("nan"))) if r["values"] else \
                        float("nan")
            rows.append(row)
        order = ["n", "dp", "displacement", "converged", "periods"] + value_cols + \
            ["wall", "start", "error"]
        df = pd.DataFrame(rows)
        for k in order:
            if k not in df:
                df[k] = float("nan")
        df = df[order]
        df.columns = [f"{k} [{self.units[k]}]" for k in order]
        df.attrs["units"] = {k: self.units[k] for k in order}
        return df

    def dataset(self):
        """xarray Dataset over (displacement, dp, n) [+ angle for traces]; units in attrs;
        unconverged points are NaN (their flag and periods are variables)."""
        import xarray as xr
        g = self.grid
        shape = g.shape
        skip = ("n", "dp", "displacement", "converged", "periods", "wall", "start", "error")
        names = [k for k in self.units if k not in skip]
        data = {k: np.full(shape, np.nan) for k in names + ["wall"]}
        conv = np.zeros(shape, np.int8)
        per = np.zeros(shape, np.int32)
        na = self.n_per_period + 1
        tr = {k: np.full(shape + (na,), np.nan) for k in self.trace_units}
        for pt in g.points():
            r = self.records.get(pt.key)
            if r is None:
                continue
            i = pt.index
            per[i] = int(r["periods"])
            data["wall"][i] = float(r.get("wall", np.nan))
            if not r["converged"]:
                continue
            conv[i] = 1
            for k in names:
                data[k][i] = r["values"].get(k, np.nan)
            for k in tr:
                y = r["traces"].get(k)
                if y is not None and len(y) == na:
                    tr[k][i] = y
        dims = ("displacement", "dp", "n")
        ds = xr.Dataset({k: (dims, v) for k, v in data.items()},
                        coords={"displacement": list(g.displacement), "dp": list(g.dp),
                                "n": list(g.speed)})
        ds["converged"] = (dims, conv)
        ds["periods"] = (dims, per)
        turn = 360.0 if self.period == "revolution" else float("nan")
        ds = ds.assign_coords(angle=np.linspace(0.0, 1.0, na) * 360.0)
        for k, v in tr.items():
            ds[k] = (dims + ("angle",), v)
            ds[k].attrs["units"] = self.trace_units[k]
            ds[k].attrs["long_name"] = f"{k[:-6]} over the last period"
        for k in names:
            ds[k].attrs["units"] = self.units[k]
        ds["wall"].attrs["units"] = "s"
        ds["converged"].attrs.update(units="1", long_name="1: periodic steady state reached")
        ds["periods"].attrs.update(units="1", long_name="periods integrated")
        ds["n"].attrs.update(units="rpm", long_name="shaft speed")
        ds["dp"].attrs.update(units="bar", long_name="pressure difference set on the rig")
        ds["displacement"].attrs.update(units="1", long_name="fraction of full displacement")
        ds["angle"].attrs.update(units="deg", long_name="shaft angle over the last period"
                                 if turn == 360.0 else "fraction of the last period x 360")
        # (not "mode": scipy's netCDF writer keeps its file mode under that attribute name)
        ds.attrs.update(rig=self.rig_name, operating_mode=self.mode, period=self.period,
                        note="NaN where converged == 0 (the table keeps those values, flagged)")
        return ds

    def save(self, out) -> dict:
        """map.csv, map.parquet, map.nc and map_summary.json in ``out``; returns the paths."""
        import pyarrow as pa
        import pyarrow.parquet as pq
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        df = self.table()
        paths = {}

        def atomic(path, write):
            tmp = path.with_name(path.name + ".part")
            try:
                write(tmp)
                os.replace(tmp, path)
            finally:
                if tmp.exists():
                    tmp.unlink()
            paths[path.suffix[1:]] = str(path)

        atomic(out / "map.csv", lambda p: df.to_csv(p, index=False))
        units = df.attrs["units"]

        def wpq(p):
            t = pa.Table.from_pandas(df, preserve_index=False)
            md = dict(t.schema.metadata or {})
            md[b"units"] = json.dumps(units).encode()
            pq.write_table(t.replace_schema_metadata(md), p)
        atomic(out / "map.parquet", wpq)
        atomic(out / "map.nc", lambda p: self.dataset().to_netcdf(p, engine="scipy"))
        summ = {"rig": self.rig_name, "points": self.grid.size,
                "converged": int(sum(1 for r in self.records.values() if r.get("converged"))),
                "failed": [r["key"] for r in self.failed], "grid": self.grid.to_dict(),
                **self.stats}
        (out / "map_summary.json").write_text(json.dumps(summ, indent=2, default=str))
        paths["summary"] = str(out / "map_summary.json")
        return paths


# ====================================================================== checkpoint
def checkpoint_path(out, key) -> Path:
    return Path(out) / f"checkpoint-{key}.jsonl"


def read_checkpoint(path: Path, key: str) -> dict:
    """Finished points of this spec (a torn last line from an interrupt is skipped)."""
    recs = {}
    if not path.is_file():
        return recs
    with open(path) as f:
        for line in f:
            try:
                r = json.loads(line)
            except ValueError:
                continue
            if isinstance(r, dict) and r.get("spec_key") == key and "key" in r:
                recs[r["key"]] = r
    return recs


class _Checkpoint:
    def __init__(self, path: Path | None):
        self.path = path
        self.f = None
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            self.f = open(path, "ab+")
            try:                          # one map at a time writes a checkpoint
                import fcntl
                fcntl.flock(self.f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except ImportError:           # pragma: no cover  (not POSIX)
                pass
            except OSError:
                self.f.close()
                raise MapError(f"another map is running on {path} (the same spec and "
                               "output folder); wait for it or use another --out") from None
            end = self.f.seek(0, os.SEEK_END)
            if end > 0:                   # a line torn by an interrupt: start a new one
                self.f.seek(end - 1)
                if self.f.read(1) != b"\n":
                    self.f.write(b"\n")

    def append(self, rec):
        if self.f is None:
            return
        self.f.write((json.dumps(rec) + "\n").encode())
        self.f.flush()
        os.fsync(self.f.fileno())

    def close(self):
        if self.f is not None:
            self.f.close()


# ====================================================================== the map
def _cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:       # pragma: no cover
        return os.cpu_count() or 1


def run_map(spec, grid=None, out=None, *, workers: int | None = None,
            scheduler: str | None = None, executor: cf.Executor | None = None,
            progress: bool = True, retry_failed: bool = False, overrides: dict | None = None,
            rig: Rig | None = None) -> MapResult:
    """Compute a map. ``spec``: a :class:`MapSpec` or a path for :func:`load_map_spec`;
    ``grid``: anything :meth:`Grid.parse` takes (default: the spec's grid, else the seed's);
    ``out``: folder for the checkpoint and (``MapResult.save``) the results - without it
    nothing is written and nothing resumes. ``stats`` of the result: computed, skipped,
    failed, workers, wall_s, points_per_s."""
    t_start = _time.perf_counter()
    if not isinstance(spec, MapSpec):
        spec = load_map_spec(spec, overrides=overrides)
    rig = rig or Rig(spec)
    grid = Grid.parse(grid, rig.default_grid)
    rig.check_grid(grid)
    payload = spec.payload()
    cp_path = checkpoint_path(out, rig.key) if out is not None else None
    ck = _Checkpoint(cp_path)             # locked: no second map on this checkpoint
    done = read_checkpoint(cp_path, rig.key) if cp_path is not None else {}
    wanted = {pt.key for pt in grid.points()}
    done = {k: r for k, r in done.items() if k in wanted}
    if retry_failed:
        done = {k: r for k, r in done.items() if r.get("converged")}
    records = dict(done)
    chains = grid.chains()
    todo = [pt for ch in chains for pt in ch if pt.key not in records]
    n_chains = sum(1 for ch in chains if any(pt.key not in records for pt in ch))

    own = None
    client = None
    try:
        if executor is None:
            if scheduler:
                try:
                    from distributed import Client
                except ImportError:
                    raise MapError("--scheduler needs dask.distributed (pip install "
                                   "\"dask[distributed]\")") from None
                client = Client(scheduler)
                client.run(_init_worker, payload)       # build the model once on every worker
                executor = own = client.get_executor(pure=False)
                n_workers = len(client.scheduler_info().get("workers", {})) or 1
            else:
                n_workers = workers or _cores()
                n_workers = max(1, min(n_workers, max(n_chains, 1)))
                if n_workers == 1 or not todo:
                    executor = own = InlineExecutor()
                    n_workers = 1
                    _release(payload, rig)         # the caller's rig serves the tasks
                else:
                    import multiprocessing as mp
                    executor = own = cf.ProcessPoolExecutor(
                        n_workers, mp_context=mp.get_context("spawn"), initializer=_init_worker,
                        initargs=(payload,))
        else:
            n_workers = getattr(executor, "_max_workers", None) or workers or 1
            if isinstance(executor, InlineExecutor):
                _release(payload, rig)
    except BaseException:
        ck.close()
        if client is not None:
            client.close()
        raise

    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=grid.size, initial=grid.size - len(todo), unit="pt",
                   desc=rig.model.flat.circuit.name, dynamic_ncols=True)
    n_failed = sum(1 for r in records.values() if not r.get("converged"))
    cursors = [0] * len(chains)
    pending: dict = {}
    computed = 0

    def start_of(ci, i):
        """Warm start of point i of chain ci: the last converged point before it."""
        for j in range(i - 1, -1, -1):
            r = records.get(chains[ci][j].key)
            if r is not None and r.get("converged") and r.get("xs_end") is not None:
                return {"xs": r["xs_end"], "zs": r.get("zs_end"), "from": r["key"]}
        return None

    def advance(ci):
        """Submit the next unfinished point of chain ci, if any."""
        ch = chains[ci]
        while cursors[ci] < len(ch) and ch[cursors[ci]].key in records:
            cursors[ci] += 1
        if cursors[ci] < len(ch):
            pt = ch[cursors[ci]]
            f = executor.submit(_solve_point, payload, pt.to_dict(), start_of(ci, cursors[ci]))
            pending[f] = (ci, pt)

    def finish(f):
        nonlocal computed, n_failed
        ci, pt = pending.pop(f)
        try:
            rec = f.result()
        except Exception as e:     # a worker that died, or a bug: recorded, the chain goes on
            rec = {"spec_key": rig.key, "key": pt.key, **pt.to_dict(), "start": "?",
                   "converged": False, "periods": 0, "error": f"{type(e).__name__}: {e}",
                   "values": {}, "traces": {}, "raw": {}, "xs_end": None, "zs_end": None,
                   "wall": float("nan")}
        computed += 1
        records[pt.key] = rec
        ck.append(rec)
        if not rec.get("converged"):
            n_failed += 1
        if bar is not None:
            bar.set_postfix(failed=n_failed, refresh=False)
            bar.update(1)
        cursors[ci] += 1
        advance(ci)

    try:
        for ci in range(len(chains)):
            advance(ci)
            # the inline executor finishes at submit: record (and checkpoint) at once, so a
            # serial map runs chain after chain
            while isinstance(executor, InlineExecutor) and pending:
                finish(next(iter(pending)))
        while pending:
            ready = [f for f in pending if f.done()]
            if not ready:
                ready, _ = cf.wait(list(pending), timeout=0.5, return_when=cf.FIRST_COMPLETED)
            for f in list(ready):
                if f in pending:
                    finish(f)
    except KeyboardInterrupt:
        if isinstance(own, cf.ProcessPoolExecutor):
            # the pool's own workers, by their process objects; the pool then fails the
            # pending futures itself (BrokenProcessPool) and its threads end
            for p in list((getattr(own, "_processes", None) or {}).values()):
                p.terminate()
            own.shutdown(wait=True)
        else:
            for f in pending:
                f.cancel()
        own = None
        raise
    finally:
        ck.close()
        if bar is not None:
            bar.close()
        if own is not None:
            own.shutdown(wait=True)
        if client is not None:
            client.close()
        with _RIGS_LOCK:                 # the caller's rig is the caller's again
            free = _RIGS.get(_payload_key(payload), [])
            if rig in free:
                free.remove(rig)
    wall = _time.perf_counter() - t_start
    stats = {"computed": computed, "skipped": grid.size - len(todo), "failed": n_failed,
             "workers": n_workers, "wall_s": wall,
             "points_per_s": computed / wall if wall > 0 else float("nan"),
             "spec_key": rig.key, "checkpoint": str(cp_path) if cp_path else None,
             "executor": "dask" if scheduler else type(executor).__name__}
    return MapResult(rig.model.flat.circuit.name, grid, rig.units(), rig.trace_units(),
                     records, stats, rig.mode, rig.periodic["n_per_period"],
                     rig.periodic["period"])


def solve_chain_serial(rig: Rig, points, start=None):
    """Reference: a chain of points run one after the other in this process with the rig's
    PeriodicRunner (each from the previous periodic state) - what a map computes."""
    out = []
    for pt in points:
        rec = rig.solve(pt, start)
        out.append(rec)
        if rec["converged"]:
            start = {"xs": rec["xs_end"], "zs": rec["zs_end"], "from": rec["key"]}
    return out
