"""Calibration problems declared in YAML (format reference: docs/calibration.md).

``load_problem(path)`` reads and checks a problem file: the rig netlist and how an operating
point sets its parameters and how the efficiencies are read from its periodic solution, the
measurement file and which points calibrate and which validate, the free parameters with
their bounds (the seed's physical ranges with ``bounds: seed``), the objective (Eq. 36-37
per point, Eq. 38-39 summed; one efficiency, their sum, both as two objectives (NSGA-II) or
decomposed: gaps against eta_v and frictions against eta_hm), and the optimiser settings.

Every error is a :class:`ProblemError` with ``file:line:column: key.path: what``; checks that
need the model (parameter names) are made when the rig is built (``levels.check_parameters``).
"""
from __future__ import annotations

import difflib
import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from hydrospice.analysis.rigspec import load_map_spec
from hydrospice.ports.errors import HydrospiceError
from hydrospice.ports.units import convert, parse_quantity
from hydrospice.solver.circuit import Mark
from hydrospice.solver.netlist import BUILTIN_PREFIX, builtin_dir
from hydrospice.solver.yamlmarks import kmark, mark_of, marked, read_yaml

from .measurements import load_measurements
from .ranges import SEED_RANGES, seed_range

__all__ = ["ProblemError", "CalibrationProblem", "load_problem", "ParamSpec", "RigSpec"]

OBJECTIVE_MODES = ("auto", "eta_v", "eta_hm", "sum", "pareto", "decomposed")
LEVELS = ("first", "second")
ALGORITHMS = ("ga", "nsga2")
REFINERS = ("none", "nelder-mead", "l-bfgs-b", "least-squares")
EFFICIENCIES = ("eta_v", "eta_hm")


class ProblemError(HydrospiceError):
    """A calibration problem file that cannot be run."""


# ====================================================================== YAML with marks
def _line_col(mark) -> tuple | None:
    """(line, column) of a YAML mark (the form ParamSpec and levels.py keep)."""
    return (mark.line, mark.column) if isinstance(mark, Mark) else mark


class _Ctx:
    def __init__(self, file):
        self.file = file

    def err(self, path, msg, mark=None):
        line, col = _line_col(mark) if mark else (None, None)
        return ProblemError(msg, file=self.file, line=line, column=col, item=path)

    def where(self, d, k) -> Mark | None:
        """Where key ``k`` of ``d`` was written, else where ``d`` begins (None if unknown)."""
        return kmark(d, k, None) or mark_of(d, None)

    def mark(self, d, k) -> tuple | None:
        return _line_col(self.where(d, k))

    def keys(self, d, path, allowed, required=()):
        if not isinstance(d, dict):
            raise self.err(path, f"expected a mapping, got {type(d).__name__}",
                           getattr(d, "mark", None))
        for k in d:
            if k not in allowed:
                close = difflib.get_close_matches(str(k), allowed, n=3)
                raise self.err(f"{path}.{k}" if path else str(k),
                               "unknown key" + (f"; did you mean {', '.join(close)}?" if close
                                                else f" (known: {', '.join(allowed)})"),
                               self.mark(d, k))
        for k in required:
            if k not in d:
                raise self.err(path, f"missing key {k!r}", getattr(d, "mark", None))

    def quantity(self, d, k, path, unit, default=None):
        if k not in d:
            return default
        try:
            return parse_quantity(d[k], unit)
        except HydrospiceError as exc:
            raise self.err(f"{path}.{k}", exc.message, self.mark(d, k)) from None

    def choice(self, d, k, path, choices, default):
        v = d.get(k, default)
        if isinstance(v, str):
            v = v.lower()
        if v not in choices:
            raise self.err(f"{path}.{k}", f"expected one of {', '.join(map(str, choices))}, "
                                          f"got {v!r}", self.mark(d, k))
        return v

    def integer(self, d, k, path, default, lo=1):
        v = d.get(k, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise self.err(f"{path}.{k}", f"expected an integer >= {lo}, got {v!r}",
                           self.mark(d, k))
        return v

    def number(self, d, k, path, default):
        v = d.get(k, default)
        if isinstance(v, str):
            try:
                v = float(v)
            except ValueError:
                pass
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.err(f"{path}.{k}", f"expected a number, got {v!r}", self.mark(d, k))
        return float(v)


# ====================================================================== specifications
@dataclass
class ParamSpec:
    """A free parameter: one value written to every model parameter in ``targets``."""
    name: str
    targets: list
    lower: float                  # SI (unit of the targets)
    upper: float
    unit: str = "1"               # display unit of reports and overlays
    mark: tuple | None = None
    raw_bounds: list = field(default_factory=list)   # as written (converted by Rig.check)
    bounds_mark: tuple | None = None
    target_unit: str = "1"        # SI unit of the targets (from the model)
    acts_on: str = "auto"         # eta_v | eta_hm | both | auto (from the model structure)

    def to_display(self, v: float) -> float:
        return convert(v, self.target_unit, self.unit) if self.unit != "1" else v

    def fmt(self, v: float) -> str:
        return f"{self.to_display(v):.6g} {self.unit}" if self.unit != "1" else f"{v:.6g}"


@dataclass
class RigSpec:
    """Everything a worker process needs to build the rig and simulate a point (picklable):
    the map spec (``analysis.maps``: which parameters set the operating point, which outputs
    give the efficiencies) and the calibration's periodic settings."""
    map_payload: dict                     # analysis.maps.MapSpec.payload()
    n_per_period: int = 144
    settle_periods: int = 1
    rtol: float = 1e-6
    atol: float = 1e-6
    tol: float = 1e-4                     # flag an evaluation whose cycle means still move
    reference_tol: float = 1e-5           # periodic convergence (reference states, confirmation)
    max_periods: int = 40
    jit: bool = False
    fixed: dict = field(default_factory=dict)     # model parameter -> value (SI or "10 um")
    ode_alone: str = "auto"               # auto | true | false (rig._Sim)
    temperature: dict = field(default_factory=dict)   # temperature.Temperature (SI values)

    def key(self) -> str:
        """Identity of the worker-side rig: the model and the integration settings. Not the
        fixed parameters: they are written into the parameter vectors the tasks carry."""
        d = asdict(self)
        d.pop("fixed")
        return hashlib.sha1(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()[:16]


@dataclass
class Selector:
    kind: str                       # all | rest | none | csv | filter | ids
    filters: dict = field(default_factory=dict)    # n (rad/s), dp (Pa), V_frac -> lists
    ids: list = field(default_factory=list)

    def pick(self, points, role, calibration=None):
        kind = self.kind
        if kind == "auto":          # the CSV's set column when it has one, else all points
            kind = "csv" if any(p.set for p in points) else "all"
        out = []
        for p in points:
            if kind == "all":
                ok = True
            elif kind == "none":
                ok = False
            elif kind == "rest":
                ok = p not in (calibration or [])
            elif kind == "csv":
                ok = p.set in ((role, "both") if p.set else ())
            elif kind == "ids":
                ok = p.id in self.ids
            else:
                ok = all(any(_match(getattr(p, k) if k != "n" else abs(p.w), v) for v in vals)
                         for k, vals in self.filters.items())
            if ok:
                out.append(p)
        return out


def _match(a, b):
    return abs(a - b) <= 1e-6 * max(abs(a), abs(b), 1e-12)


@dataclass
class CalibrationProblem:
    name: str
    file: str
    base_dir: str
    rig: RigSpec
    measurements: str
    measurement_options: dict
    parameters: list[ParamSpec]
    level: str = "second"
    efficiencies: tuple = ("eta_v", "eta_hm")
    mode: str = "auto"
    algorithm: str = "ga"
    population: int = 16
    generations: int = 10
    seed: int = 1
    workers: int | None = None
    refine: str = "none"
    refine_maxfev: int = 60
    joint: str = "auto"           # decomposed: a final joint refinement of all parameters
    identifiability: bool = True
    fast_path: bool = True
    calibration: Selector = field(default_factory=lambda: Selector("auto"))
    validation: Selector = field(default_factory=lambda: Selector("auto"))
    out: str | None = None
    confirm: bool = True
    plots: bool = True
    raw: dict = field(default_factory=dict)

    # ------------------------------------------------------------------ points
    def load_points(self, rig_mode: str = "motor"):
        """(MeasurementSet, calibration points, validation points, notes)."""
        ms = load_measurements(self.measurements, **self.measurement_options)
        notes = []
        usable = []
        for p in ms.points:
            if p.mode != rig_mode:
                notes.append(f"{p.file}:{p.line}: not used: mode {p.mode}, the rig is a "
                             f"{rig_mode}")
                continue
            if p.set == "exclude":
                notes.append(f"{p.file}:{p.line}: not used: set exclude")
                continue
            usable.append(p)
        cal = self.calibration.pick(usable, "calibration")
        val = self.validation.pick(usable, "validation", cal)
        return ms, cal, val, notes

    def digest(self) -> str:
        """Fingerprint of everything that determines the result (for checkpoints)."""
        d = {"rig": asdict(self.rig), "params": [asdict(p) | {"mark": None,
                                                              "bounds_mark": None}
                                                 for p in self.parameters],
             "level": self.level, "eff": list(self.efficiencies), "mode": self.mode,
             "alg": self.algorithm, "pop": self.population, "gen": self.generations,
             "seed": self.seed, "refine": self.refine, "maxfev": self.refine_maxfev,
             "joint": self.joint,
             "fast": self.fast_path,
             "meas": hashlib.sha256(Path(self.measurements).read_bytes()).hexdigest()
             if Path(self.measurements).exists() else None,
             "fixed": self.rig.fixed, "identifiability": self.identifiability,
             "cal": asdict(self.calibration), "val": asdict(self.validation)}
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()


# ====================================================================== loader
TOP = ("name", "description", "rig", "measurements", "points", "parameters", "fixed",
       "objective", "optimizer", "output")
RIG = ("map", "netlist", "set", "periodic", "temperature")
PERIODIC = ("n_per_period", "settle_periods", "rtol", "atol", "tol", "reference_tol",
            "max_periods", "jit", "ode_alone")
TEMPERATURE = ("column", "param", "viscosity", "nu40", "nu100", "rho")
TEMPERATURE_COLUMNS = ("T_oil", "T_A", "T_B", "T_dr", "high")
OBJECTIVE = ("level", "efficiencies", "mode")
OPTIMIZER = ("algorithm", "population", "generations", "seed", "workers", "refine",
             "refine_maxfev", "identifiability", "fast_path", "joint")
OUTPUT = ("dir", "confirm", "plots")
MEAS = ("file", "V_g_max", "mode", "high_port", "p_low")


def _resolve_path(base: Path, s: str) -> Path:
    if s.startswith(BUILTIN_PREFIX):
        return builtin_dir() / s[len(BUILTIN_PREFIX):]
    p = Path(s)
    return p if p.is_absolute() else (base / p)


def load_problem(path, overrides: dict | None = None) -> CalibrationProblem:
    """Read a problem file. ``overrides``: top-level sections merged over the file's (tests,
    CLI), e.g. ``{"optimizer": {"workers": 1}}``."""
    path = Path(path)
    file = str(path)
    if not path.exists():
        raise ProblemError("problem file not found", file=file)
    doc = read_yaml(path, file, error=ProblemError, what="problem")
    if doc is None:
        raise ProblemError("empty problem file", file=file)
    return problem_from_dict(doc, file, path.resolve().parent, overrides)


def problem_from_dict(doc, file="<dict>", base_dir=".", overrides=None) -> CalibrationProblem:
    cx = _Ctx(file)
    base = Path(base_dir)
    _merge_overrides(doc, overrides)
    cx.keys(doc, "", TOP, required=("rig", "measurements", "parameters"))
    name = str(doc.get("name") or Path(file).stem)
    rd = doc["rig"]
    if isinstance(rd, str):
        rd = marked({"map": rd}, cx.where(doc, "rig"))
    rig, mspec = _rig_spec(cx, rd, base)
    mpath, mopts = _measurements(cx, doc, base, (mspec.map or {}).get("mode", "motor"))
    params = _parameters(cx, doc)
    # ---------------------------------------------------------------- fixed
    fixed = {}
    fd = doc.get("fixed") or {}
    if not isinstance(fd, dict):
        raise cx.err("fixed", "expected a mapping model.parameter: value", cx.mark(doc, "fixed"))
    for k, v in fd.items():
        fixed[str(k)] = (v, cx.mark(fd, k))
    rig.fixed = {k: v for k, (v, _) in fixed.items()}
    level, effs, mode = _objective(cx, doc)
    prob = CalibrationProblem(
        name=name, file=file, base_dir=str(base), rig=rig, measurements=str(mpath),
        measurement_options=mopts, parameters=params, level=level,
        efficiencies=tuple(effs), mode=mode, raw=dict(doc), **_optimizer(cx, doc, mode))
    # ---------------------------------------------------------------- points
    pts = doc.get("points", marked())
    cx.keys(pts, "points", ("calibration", "validation"))
    prob.calibration = _selector(cx, pts, "calibration", "auto")
    prob.validation = _selector(cx, pts, "validation", "auto")
    # ---------------------------------------------------------------- output
    od = doc.get("output", marked())
    cx.keys(od, "output", OUTPUT)
    if "dir" in od:
        prob.out = str(_resolve_path(base, str(od["dir"])))
    prob.confirm = bool(od.get("confirm", True))
    prob.plots = bool(od.get("plots", True))
    prob._marks = {"fixed": {k: m for k, (_, m) in fixed.items()},
                   "rig.temperature": cx.mark(rd, "temperature") if "temperature" in rd
                   else None,
                   "rig.periodic": cx.mark(rd, "periodic") if "periodic" in rd else None}
    return prob


def _merge_overrides(doc, overrides):
    """Top-level sections of ``overrides`` merged over the document's (in place)."""
    for k, v in (overrides or {}).items():
        if isinstance(v, dict) and isinstance(doc.get(k), dict):
            merged = marked(doc[k], mark_of(doc[k], None), getattr(doc[k], "kmarks", None),
                            getattr(doc[k], "vmarks", None))
            merged.update(v)
            doc[k] = merged
        else:
            doc[k] = v


def _rig_spec(cx, rd, base: Path):
    """rig: the map spec (or rig netlist), its ``set:`` overrides, periodic settings and
    temperature; returns ``(RigSpec, MapSpec)``."""
    cx.keys(rd, "rig", RIG)
    if ("map" in rd) == ("netlist" in rd):
        raise cx.err("rig", "give map: (a rig spec file, analysis/rigspec.py) or netlist: (a rig "
                            "netlist with a map: block or a *_map.yaml beside it)",
                     getattr(rd, "mark", None))
    key = "map" if "map" in rd else "netlist"
    ref = _resolve_path(base, str(rd[key]))
    if not ref.exists():
        raise cx.err(f"rig.{key}", f"file not found: {ref}", cx.mark(rd, key))
    ov = {}
    if "set" in rd:
        if not isinstance(rd["set"], dict):
            raise cx.err("rig.set", "expected a mapping of dotted.path: value", cx.mark(rd, "set"))
        ov = {str(k): v for k, v in rd["set"].items()}
    try:
        mspec = load_map_spec(ref, overrides=ov)
    except HydrospiceError as exc:
        raise ProblemError(f"rig.{key}: {exc}", file=cx.file,
                           line=cx.mark(rd, key)[0] if cx.mark(rd, key) else None) from None
    rig = RigSpec(map_payload=mspec.payload())
    per = rd.get("periodic", marked())
    if per:
        cx.keys(per, "rig.periodic", PERIODIC)
        rig.n_per_period = cx.integer(per, "n_per_period", "rig.periodic", rig.n_per_period, 4)
        rig.settle_periods = cx.integer(per, "settle_periods", "rig.periodic",
                                        rig.settle_periods, 0)
        rig.max_periods = cx.integer(per, "max_periods", "rig.periodic", rig.max_periods, 2)
        for k in ("rtol", "atol", "tol", "reference_tol"):
            setattr(rig, k, cx.number(per, k, "rig.periodic", getattr(rig, k)))
        rig.jit = bool(per.get("jit", False))
        oa = per.get("ode_alone", "auto")
        oa = {True: "true", False: "false"}.get(oa, oa)
        if oa not in ("auto", "true", "false"):
            raise cx.err("rig.periodic.ode_alone", f"expected auto, true or false, got {oa!r}",
                         cx.mark(per, "ode_alone"))
        rig.ode_alone = oa
    if "temperature" in rd:
        rig.temperature = _temperature(cx, rd["temperature"], cx.mark(rd, "temperature"))
    return rig, mspec


def _measurements(cx, doc, base: Path, mode: str):
    """measurements: the file (checked to exist) and the reader's options."""
    md = doc["measurements"]
    mopts = {}
    if isinstance(md, dict):
        cx.keys(md, "measurements", MEAS, required=("file",))
        mfile = md["file"]
        if "V_g_max" in md:
            mopts["V_g_max"] = cx.quantity(md, "V_g_max", "measurements", "m^3")
        if "p_low" in md:
            mopts["p_low"] = cx.quantity(md, "p_low", "measurements", "Pa")
        for k in ("mode", "high_port"):
            if k in md:
                mopts[k] = str(md[k])
    else:
        mfile = md
    mpath = _resolve_path(base, str(mfile))
    if not mpath.exists():
        raise cx.err("measurements", f"measurement file not found: {mpath}",
                     cx.mark(doc, "measurements"))
    mopts.setdefault("mode", mode)
    return mpath, mopts


def _parameters(cx, doc) -> list:
    """parameters: the free parameters (bounds converted once the model is known)."""
    pd = doc["parameters"]
    if not isinstance(pd, dict) or not pd:
        raise cx.err("parameters", "expected a mapping name: {targets, bounds}",
                     cx.mark(doc, "parameters"))
    params = []
    for pname, spec in pd.items():
        path = f"parameters.{pname}"
        pm = cx.mark(pd, pname)
        if isinstance(spec, (str, list)):
            spec = marked({"targets": spec}, cx.where(pd, pname))
        cx.keys(spec, path, ("targets", "bounds", "unit", "acts_on"), required=("targets",))
        tg = spec["targets"]
        tg = [tg] if isinstance(tg, str) else list(tg)
        if not tg or not all(isinstance(t, str) for t in tg):
            raise cx.err(f"{path}.targets", "expected a model parameter name or a list of "
                                            "them", cx.mark(spec, "targets"))
        ps = _bounds(cx, pname, spec, path, tg, pm)
        ps.acts_on = cx.choice(spec, "acts_on", path, ("auto", "eta_v", "eta_hm", "both"), "auto")
        params.append(ps)
    return params


def _objective(cx, doc):
    """objective: ``(level, efficiencies, mode)``."""
    ob = doc.get("objective", marked())
    cx.keys(ob, "objective", OBJECTIVE)
    level = cx.choice(ob, "level", "objective", LEVELS, "second")
    effs = ob.get("efficiencies", ["eta_v", "eta_hm"])
    effs = [effs] if isinstance(effs, str) else list(effs)
    for e in effs:
        if e not in EFFICIENCIES:
            raise cx.err("objective.efficiencies", f"unknown efficiency {e!r} (eta_v, eta_hm)",
                         cx.mark(ob, "efficiencies"))
    mode = cx.choice(ob, "mode", "objective", OBJECTIVE_MODES, "auto")
    if mode in ("eta_v", "eta_hm"):
        effs = [mode]
    if mode in ("sum", "pareto", "decomposed") and len(effs) < 2:
        raise cx.err("objective.mode", f"mode {mode} needs both efficiencies",
                     cx.mark(ob, "mode"))
    return level, effs, mode


def _optimizer(cx, doc, mode: str) -> dict:
    """optimizer: the CalibrationProblem fields it sets."""
    opt = doc.get("optimizer", marked())
    cx.keys(opt, "optimizer", OPTIMIZER)
    alg = cx.choice(opt, "algorithm", "optimizer", ALGORITHMS, "nsga2" if mode == "pareto"
                    else "ga")
    if mode == "pareto":
        alg = "nsga2"
    workers = opt.get("workers", None)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 0):
        raise cx.err("optimizer.workers", f"expected an integer >= 0 (0/1: in process), got "
                                          f"{workers!r}", cx.mark(opt, "workers"))
    joint = opt.get("joint", "auto")
    joint = {True: "true", False: "false"}.get(joint, joint) if isinstance(joint, bool) \
        else joint
    if joint not in ("auto", "true", "false"):
        raise cx.err("optimizer.joint", f"expected auto, true or false, got {joint!r}",
                     cx.mark(opt, "joint"))
    return dict(
        algorithm=alg,
        population=cx.integer(opt, "population", "optimizer", 16, 2),
        generations=cx.integer(opt, "generations", "optimizer", 10, 1),
        seed=cx.integer(opt, "seed", "optimizer", 1, 0), workers=workers,
        refine=cx.choice(opt, "refine", "optimizer", REFINERS, "none"),
        refine_maxfev=cx.integer(opt, "refine_maxfev", "optimizer", 60, 1),
        joint=joint,
        identifiability=bool(opt.get("identifiability", True)),
        fast_path=bool(opt.get("fast_path", True)))


def _temperature(cx, td, mark) -> dict:
    """rig.temperature: which measured temperature sets which model parameter."""
    path = "rig.temperature"
    if not isinstance(td, dict):
        raise cx.err(path, "expected a mapping {column, param} or {column, viscosity, nu40, "
                           "nu100[, rho]}", mark)
    cx.keys(td, path, TEMPERATURE)
    out = {"column": str(td.get("column", "T_oil"))}
    if out["column"] not in TEMPERATURE_COLUMNS:
        raise cx.err(f"{path}.column", f"expected one of {', '.join(TEMPERATURE_COLUMNS)}, got "
                                       f"{out['column']!r}", cx.mark(td, "column"))
    if ("param" in td) == ("viscosity" in td):
        raise cx.err(path, "give param: (a temperature parameter of the model, e.g. fluid.T) "
                           "or viscosity: (a dynamic-viscosity parameter, e.g. fluid.mu0, "
                           "with nu40 and nu100)", mark)
    if "param" in td:
        out["param"] = str(td["param"])
        for k in ("nu40", "nu100", "rho"):
            if k in td:
                raise cx.err(f"{path}.{k}", "only with viscosity:", cx.mark(td, k))
        return out
    out["viscosity"] = str(td["viscosity"])
    for k in ("nu40", "nu100"):
        if k not in td:
            raise cx.err(path, f"viscosity: needs {k} (kinematic viscosity, e.g. 46 cSt)", mark)
        out[k] = cx.quantity(td, k, path, "m^2/s")
        if not out[k] > 2e-6:
            raise cx.err(f"{path}.{k}", "the Walther equation needs a viscosity above 2 cSt",
                         cx.mark(td, k))
    if not out["nu40"] > out["nu100"]:
        raise cx.err(f"{path}.nu100", "nu100 must be below nu40", cx.mark(td, "nu100"))
    if "rho" in td:
        out["rho"] = cx.quantity(td, "rho", path, "kg/m^3")
    return out


def _bounds(cx, pname, spec, path, targets, pm) -> ParamSpec:
    """Bounds are converted to the targets' unit when the model is known (``Rig.check``)."""
    b = spec.get("bounds", "seed")
    unit = spec.get("unit")
    bm = cx.mark(spec, "bounds")
    if b == "seed":
        r = seed_range(pname)
        if r is None:
            raise cx.err(f"{path}.bounds", f"no seed range for {pname!r} (seed ranges exist for "
                                           f"{', '.join(SEED_RANGES)}): give bounds: [lo, hi]",
                         bm)
        lo, hi, u = r
        unit = unit or u
        b = [f"{lo} {u}", f"{hi} {u}"]
    if not isinstance(b, list) or len(b) != 2 or any(isinstance(x, (bool, list, dict))
                                                      for x in b):
        raise cx.err(f"{path}.bounds", "expected [lower, upper] or 'seed'", bm)
    if unit is None:
        for x in b:
            if isinstance(x, str) and not _is_number(x):
                unit = _short(x)
                break
    ps = ParamSpec(pname, targets, float("nan"), float("nan"), str(unit or "1"), pm)
    ps.raw_bounds = list(b)
    ps.bounds_mark = bm
    return ps


def _is_number(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


def _short(s: str) -> str:
    """The unit part of '25 um'."""
    parts = s.split(None, 1)
    return parts[1] if len(parts) == 2 else "1"


def _selector(cx, pts, role, default) -> Selector:
    v = pts.get(role, default)
    m = cx.mark(pts, role)
    if isinstance(v, str):
        v = v.lower()
        allowed = ("auto", "all", "none", "csv") + (("rest",) if role == "validation" else ())
        if v not in allowed:
            raise cx.err(f"points.{role}", f"expected {', '.join(allowed)}, a list of point "
                                           "names or {n: [...], dp: [...], V_frac: [...]}", m)
        return Selector(v)
    if isinstance(v, list):
        return Selector("ids", ids=[str(x) for x in v])
    if isinstance(v, dict):
        cx.keys(v, f"points.{role}", ("n", "dp", "V_frac"))
        units = {"n": "rad/s", "dp": "Pa", "V_frac": "1"}
        filt = {}
        for k, vals in v.items():
            vals = vals if isinstance(vals, list) else [vals]
            out = []
            for x in vals:
                if k == "n" and isinstance(x, (int, float)):
                    x = f"{x} rpm"
                if k == "dp" and isinstance(x, (int, float)):
                    x = f"{x} bar"
                try:
                    out.append(parse_quantity(x, units[k]))
                except HydrospiceError as exc:
                    raise cx.err(f"points.{role}.{k}", exc.message, cx.mark(v, k)) from None
            filt[k] = out
        return Selector("filter", filters=filt)
    raise cx.err(f"points.{role}", "expected all, none, csv, rest, a list of names or a "
                                   "mapping of values", m)
