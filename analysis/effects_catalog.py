"""The catalog of candidate physical effects that ``analysis.diagnose`` tries on a unit model.

Every candidate is a real physical submodel with one or two parameters of physical range:
either a component of ``library/effects`` added to the rig by one netlist line with
``connect:`` (kind ``component``), or an existing parameter of the model set free (kind
``parameter``). For each the catalog says what it acts on, how its error looks, the range of
its parameters and the value that switches it off (where its fit starts).

User candidates (plugins). A component class in any Python file becomes a candidate when it
has a ``candidate`` class attribute (a dict with the fields of ``Candidate``)::

    class MyLoss(Component, type_name="my.Loss"):
        candidate = {"key": "my_loss", "title": "my loss", "acts_on": "eta_hm",
                     "signature": "a torque loss ~ n^1.5",
                     "params": [{"name": "k", "lo": 0, "hi": 1e-3, "off": 0, "unit": "N*m*s/rad"}],
                     "connect": {"flange": "{unit}.shaft"}}
        ...

The file is found without editing the project: name it with ``hydrospice diagnose --plugin
FILE``, in the environment variable ``HYDROSPICE_PLUGINS`` (files or folders, separated by
the path separator), in the rig netlist's own ``plugins:``, or install a package that
declares the entry point group ``hydrospice.plugins`` (docs/diagnosis.md).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from importlib.metadata import entry_points
from pathlib import Path
from typing import Callable

import numpy as np

import hydrospice.library  # noqa: F401  (registers the library, its effects among them)
from hydrospice.components import REGISTRY
from hydrospice.ports.errors import HydrospiceError
from hydrospice.solver import plugins as netlist_plugins
from hydrospice.solver.circuit import Mark


@dataclass
class CParam:
    """A free parameter of a candidate: physical range [lo, hi] (SI; factors of the current
    value when ``rel``), the value ``off`` where the effect is absent (the fit's start; None:
    the model's current value),
    display unit, and a linear or logarithmic fitting scale."""
    name: str
    lo: float
    hi: float
    off: float | None
    unit: str = "1"
    scale: str = "lin"
    rel: bool = False
    doc: str = ""


@dataclass
class Candidate:
    key: str
    title: str
    acts_on: str                         # eta_v | eta_hm
    signature: str                       # how its error looks, in words
    params: list
    kind: str = "component"              # component | parameter
    type: str | None = None              # component type (kind component)
    connect: dict | None = None          # port -> "{unit}.shaft" ...
    fixed: Callable | dict | None = None  # rig -> {param: SI value} (netlist values)
    derived: Callable | None = None      # (rig, (points, prediction, measured)) -> {param: SI}
    exact_off: bool = True               # 'off' values give exactly the rig without it
    scan: str = "coarse"                 # screening grid: coarse | fine (thresholds)
    follow: tuple = ()                   # component params set with the displacement (beta)
    targets: dict | None = None          # kind parameter: CParam.name -> [patterns: names, or
    #                                      "<TYPE>.PARAM" of the unit's components by type]
    source: str = "library"
    note: str = ""

    def __post_init__(self):
        self.params = [p if isinstance(p, CParam) else CParam(**p) for p in self.params]
        if not 1 <= len(self.params) <= 2:
            raise HydrospiceError(f"candidate {self.key}: one or two free parameters, got "
                                  f"{len(self.params)}")


# ------------------------------------------------------------------ geometry from the rig
def unit_geometry(rig) -> dict:
    """n_p, D_pi, R_A, beta of the rig's chamber set (SI)."""
    g = rig.unit_geometry()
    return {k: g[k] for k in ("n_p", "D_pi", "R_A", "beta")}


def _geom(*keys):
    def f(rig):
        g = unit_geometry(rig)
        return {k: g[k] for k in keys}
    return f


def _case_pressure(rig):
    return rig.case_pressure()


def _piston_churning_fixed(rig):
    g = unit_geometry(rig)
    return {"n_p": g["n_p"], "R_m": g["R_A"], "D_pi": g["D_pi"], "l": 1.5 * g["D_pi"],
            "p_case": _case_pressure(rig)}


def _block_fixed(rig):
    g = unit_geometry(rig)
    stroke = 2 * g["R_A"] * math.sin(rig.unit_geometry()["beta_max"])
    return {"D_cb": 2 * (g["R_A"] + g["D_pi"]), "L_cb": stroke + 2 * g["D_pi"],
            "p_case": _case_pressure(rig)}


def leakage_conductance(rig, baseline) -> float:
    """K_ref (m^3): the unit's rigid leakage conductance x mu, least squares of
    Q_dr mu = K ((p_A - p_case) + (p_B - p_case)) over the points of the lowest pressure
    difference (where a pressure-dependent part is smallest), from the measured drain when
    the data have it, else from the model's drain."""
    pts, res, measured = baseline
    pc = _case_pressure(rig)
    mu = pts["mu"].fillna(rig.viscosity()).to_numpy()
    p_lp = pts["p_LP"].fillna(rig.rig.p_low_fixed).to_numpy()
    dp = pts["dp"].to_numpy()
    drive = (p_lp - pc) + (p_lp + dp - pc)
    q = measured["Q_dr"] if measured is not None and "Q_dr" in measured and \
        measured["Q_dr"].notna().any() else res["Q_dr"]
    y = q.to_numpy() * mu
    ok = np.isfinite(y) & np.isfinite(drive)
    low = ok & (dp <= np.min(dp[ok]) * 1.05)
    sel = low if low.sum() >= 1 else ok
    return float(np.sum(y[sel] * drive[sel]) / np.sum(drive[sel] ** 2))


def _leak_fixed(rig, baseline):
    return {"K_ref": leakage_conductance(rig, baseline)}


def _filling_fixed(rig):
    return _geom("n_p", "D_pi", "R_A", "beta")(rig)


_PORTS = {"A": "{unit}.A", "B": "{unit}.B"}
_SHAFT = {"flange": "{unit}.shaft"}

BUILTIN = [
    Candidate("shaft_seal", "shaft seal friction (constant + speed)", "eta_hm",
              "a torque loss T0 + c_w w: the eta_hm error falls with pressure (~1/dp) and the "
              "c_w part grows with speed",
              [CParam("T0", 0.0, 3.0, 0.0, "N*m", doc="constant seal torque"),
               CParam("c_w", 0.0, 0.01, 0.0, "N*m*s/rad", doc="speed coefficient")],
              type="effects.ShaftSealFriction", connect=_SHAFT),
    Candidate("piston_churning", "piston churning (Eq. 20)", "eta_hm",
              "a torque loss ~ w^2 independent of pressure: the eta_hm error grows with n^2/dp",
              [CParam("C_d", 0.0, 2.0, 0.0, "1", doc="drag coefficient of a piston")],
              type="effects.PistonChurning", connect=_SHAFT, fixed=_piston_churning_fixed),
    Candidate("block_churning", "cylinder block churning (Eq. 33)", "eta_hm",
              "a viscous torque loss ~ mu w independent of pressure: the eta_hm error grows "
              "with n/dp",
              [CParam("h_ca", 0.3e-3, 20e-3, 20e-3, "mm", scale="log",
                      doc="radial clearance block / casing")],
              type="effects.BlockChurning", connect=_SHAFT, fixed=_block_fixed,
              exact_off=False, note="a block always churns: its 'off' is the widest clearance"),
    Candidate("bearing_friction", "bearing friction with load (SKF)", "eta_hm",
              "rolling ~ load^0.31 (nu n)^0.6 plus sliding ~ load: the eta_hm error grows "
              "slowly with speed and is nearly constant in pressure",
              [CParam("f_roll", 0.0, 1.0, 0.0, "1", doc="rolling friction coefficient"),
               CParam("mu_sl", 0.0, 0.15, 0.0, "1", doc="sliding friction coefficient")],
              type="effects.BearingFriction", connect={**_SHAFT, **_PORTS},
              fixed=_geom("n_p", "D_pi", "beta"), follow=("beta",)),
    Candidate("coulomb_pressure", "Coulomb friction of pistons and ball joints (~ pressure load)",
              "eta_hm",
              "a torque loss proportional to the pressure load, c dp V_g / 2 pi: a constant "
              "eta_hm error, independent of speed and pressure",
              [CParam("c", 0.0, 0.05, 0.0, "1", doc="friction / theoretical torque")],
              type="effects.PressureLoadFriction", connect={**_SHAFT, **_PORTS},
              fixed=_geom("n_p", "D_pi", "R_A", "beta"), follow=("beta",)),
    Candidate("elastic_gap", "pressure-dependent gap height (elastic deformation)", "eta_v",
              "extra leakage K ((1 + k dp)^3 - 1) dp / mu: the eta_v error grows with dp^2/n, "
              "the drain grows faster than dp",
              [CParam("k", 0.0, 1e-8, 0.0, "1/bar", doc="relative gap growth per pressure")],
              type="effects.ElasticGapLeakage",
              connect={**_PORTS, "case": "{unit}.case"}, derived=_leak_fixed),
    Candidate("heated_gap", "viscosity drop with leakage heating", "eta_v",
              "extra leakage K (exp(alpha xi dp / (rho c_p)) - 1) dp / mu: the eta_v error "
              "grows with dp^2/n and faster, the drain grows faster than dp",
              [CParam("xi", 0.0, 1.0, 0.0, "1", doc="part of the throttling heat kept in the gap")],
              type="effects.HeatedGapLeakage",
              connect={**_PORTS, "case": "{unit}.case"}, derived=_leak_fixed),
    Candidate("dead_volume", "compression losses of dead volumes", "eta_v",
              "compression flow ~ V_dead dp / B per stroke: the eta_v error grows with dp and "
              "does not depend on speed; no change of the drain",
              [CParam("V_dead", 0.3, 6.0, 1.0, "cm^3", scale="log", rel=True,
                      doc="chamber dead volume (factor of the model's)")],
              kind="parameter", targets={"V_dead": ["<bentaxis.*ChamberSet>.V_dead"]}),
    Candidate("port_channels", "pressure drop in the port channels", "eta_hm",
              "a throttling loss ~ rho Q^2 / (Cq A)^2 between the ports and the chambers: the "
              "eta_hm error grows with n^2/dp (motor: less torque, pump: more)",
              [CParam("Cq_max", 0.15, 0.9, None, "1",
                      doc="discharge coefficient of the port / kidney openings")],
              kind="parameter", targets={"Cq_max": ["<bentaxis.ValvePlateTable>.Cq_max"]}),
    Candidate("incomplete_filling", "incomplete filling at high speed", "eta_v",
              "a delivered-flow loss above a critical speed (pump mode), independent of "
              "pressure: the eta_v error is zero at low speed and grows beyond n_crit",
              [CParam("A_s", 5e-6, 2e-3, 2e-3, "mm^2", scale="log",
                      doc="effective area of the suction path")],
              type="effects.IncompleteFilling",
              connect={**_PORTS, "flange": "{unit}.shaft"}, fixed=_filling_fixed,
              follow=("beta",), scan="fine"),
]


# ------------------------------------------------------------------ plugins
def import_plugin(path) -> object:
    """Import a user's Python file once (shared with the netlist loader's plugin cache)."""
    path = Path(path).expanduser().resolve()
    return netlist_plugins.import_plugin(path, str(path), Mark(str(path)))


def discover_plugins(files=()) -> list:
    """Import user plugin files: ``files``, the entries of HYDROSPICE_PLUGINS (files or
    folders of *.py) and the ``hydrospice.plugins`` entry points. Returns the paths/names."""
    found = []
    for f in files or ():
        import_plugin(f)
        found.append(str(f))
    for entry in filter(None, os.environ.get("HYDROSPICE_PLUGINS", "").split(os.pathsep)):
        p = Path(entry).expanduser()
        for f in (sorted(p.glob("*.py")) if p.is_dir() else [p]):
            import_plugin(f)
            found.append(str(f))
    try:
        for ep in entry_points(group="hydrospice.plugins"):
            ep.load()
            found.append(f"entry point {ep.name}")
    except Exception:  # pragma: no cover - metadata problems never stop a diagnosis
        pass
    return found


def catalog(keys=None, plugins=()) -> list[Candidate]:
    """The built-in candidates plus every registered component type that declares a
    ``candidate`` attribute (plugins). ``keys``: only these (by key), in the catalog's order."""
    discover_plugins(plugins)
    cands = list(BUILTIN)
    have = {c.key for c in cands}
    for tname, cls in sorted(REGISTRY.items()):
        info = getattr(cls, "candidate", None)
        if not isinstance(info, dict):
            continue
        d = dict(info)
        d.setdefault("type", tname)
        d.setdefault("kind", "component")
        d.setdefault("source", f"plugin {cls.__module__}")
        if d.get("key") in have:
            cands = [c for c in cands if c.key != d["key"]]
        try:
            cands.append(Candidate(**d))
        except TypeError as e:
            raise HydrospiceError(f"component {tname}: bad candidate declaration ({e})") from None
        have.add(d["key"])
    if keys:
        keys = list(keys)
        unknown = [k for k in keys if k not in {c.key for c in cands}]
        if unknown:
            raise HydrospiceError(f"unknown candidate(s) {', '.join(unknown)}; known: "
                                  + ", ".join(c.key for c in cands))
        cands = [c for c in cands if c.key in keys]
    return cands
