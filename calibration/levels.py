"""First and second level of the seed's calibration (section 7.2), run from a problem.

Second level (Eq. 38-39): ONE parameter set over every calibration point (all speeds,
pressures and displacements); first level (Eq. 36-37): one set PER calibration point, all
points' GAs advancing in lockstep, then a lookup table over (n, dp, V_frac)
(``lookup.LookupTable``) that gives parameters for intermediate points - the validation
points are simulated with interpolated sets.

Stages (``plan_stages``), from the objective mode and the model's structure:

* ``decomposed`` (the default when both efficiencies are measured and the structure allows
  it): the parameters that can change eta_v (the state parameters: gaps) are fitted to
  eta_v first; the parameters that act on eta_hm only (output-only parameters, frictions of
  a speed-driven rig) are then fitted to eta_hm with the first stage's result fixed. The
  second stage runs on the stored trajectories (``fastpath``): no integration at all.
* ``sum``: one GA on F_v + F_hm; ``pareto``: NSGA-II on (F_v, F_hm), the reported set is the
  front member with the least sum; ``eta_v`` / ``eta_hm``: one efficiency.

After the GA (and the optional local refinement) of every stage: the spread of the
parameters (final population; linearised standard deviations and correlations from the
residual Jacobian at the optimum - which parameters the data pin down), and a confirmation
of every reported optimum by full simulations (periodic convergence) at the calibration and
validation points. Checkpoint after every generation (``out/checkpoint.pkl`` and a JSON
sidecar, ``checkpoint.py``); ``resume=True`` continues an interrupted run. The spread of the
parameters is computed in ``spread.py``.
"""
from __future__ import annotations

import difflib
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from hydrospice.ports.errors import HydrospiceError
from hydrospice.ports.units import convert, parse_quantity

from .checkpoint import Checkpoint
from .evaluate import Evaluator, Reference
from .executors import make_executor
from .lookup import LookupTable
from .optimize import Job, front_of, make_algorithm, objectives, refine_job, run_jobs
from .problem import CalibrationProblem, ProblemError
from .report import write_reports
from .rig import CalRig, init_worker, register_rig
from .spread import parameter_spread


# ====================================================================== checks
def check_parameters(problem: CalibrationProblem, rig: CalRig):
    """Targets exist and share a unit; bounds in that unit and inside the parameters'
    declared bounds; fixed parameters exist and are not free or operating ones."""
    m = rig.model
    table = m.structure.table.params
    used = {}
    operating = set(rig.map.speed) | set(rig.map.p_high) | set(rig.map.p_low) | \
        set(rig.map.follow) | set((rig.map.disp or {}).get("params", []))

    def err(ps, item, msg, mark=None):
        mark = mark or ps.mark
        return ProblemError(msg, file=problem.file, line=mark[0] if mark else None,
                            column=mark[1] if mark else None,
                            item=f"parameters.{ps.name}.{item}")

    for ps in problem.parameters:
        units = set()
        for t in ps.targets:
            try:
                i = m.param_index(t)
            except HydrospiceError as exc:
                raise err(ps, "targets", exc.message) from None
            if t in used:
                raise err(ps, "targets", f"{t} is also a target of {used[t]}")
            if t in operating:
                raise err(ps, "targets", f"{t} is set by the operating point (map spec)")
            used[t] = ps.name
            units.add(table[i].unit)
        if len(units) > 1:
            raise err(ps, "targets", f"targets of different units {sorted(units)}")
        ps.target_unit = units.pop()
        vals = []
        for b in ps.raw_bounds:
            try:
                vals.append(parse_quantity(b, ps.target_unit))
            except HydrospiceError as exc:
                raise err(ps, "bounds", exc.message, ps.bounds_mark) from None
        ps.lower, ps.upper = vals
        if not ps.lower < ps.upper:
            raise err(ps, "bounds", f"lower bound {ps.raw_bounds[0]!r} is not below the upper "
                                    f"{ps.raw_bounds[1]!r}", ps.bounds_mark)
        for t in ps.targets:
            sp = table[m.param_index(t)]
            if sp.lower is not None and ps.lower < sp.lower:
                raise err(ps, "bounds", f"lower bound below the lowest value of {t} "
                                        f"({sp.lower:g} {sp.unit})", ps.bounds_mark)
            if sp.upper is not None and ps.upper > sp.upper:
                raise err(ps, "bounds", f"upper bound above the highest value of {t} "
                                        f"({sp.upper:g} {sp.unit})", ps.bounds_mark)
        if ps.unit != "1":
            try:
                convert(1.0, ps.target_unit, ps.unit)
            except Exception:
                raise err(ps, "unit", f"display unit {ps.unit!r} does not fit {ps.target_unit}")
    marks = getattr(problem, "_marks", {}).get("fixed", {})
    for k in problem.rig.fixed:
        mk = marks.get(k)
        where = dict(file=problem.file, line=mk[0] if mk else None,
                     column=mk[1] if mk else None, item=f"fixed.{k}")
        if k not in m.param_names:
            close = difflib.get_close_matches(k, m.param_names, n=3)
            raise ProblemError("no such model parameter" +
                               (f"; did you mean {', '.join(close)}?" if close else ""), **where)
        if k in used:
            raise ProblemError(f"also a target of the free parameter {used[k]}", **where)
        if k in operating:
            raise ProblemError("set by the operating point (map spec)", **where)


@dataclass
class Stage:
    name: str
    free: list                 # parameter indices
    effs: list
    pareto: bool = False
    refine_only: bool = False      # no GA: a local refinement from the stages before


def plan_stages(problem: CalibrationProblem, rig: CalRig, effs):
    """The stages and the parameters' classification (state / output-only, acts on)."""
    m = rig.model
    ev, ehm, state = rig.eta_deps()
    info = []
    for ps in problem.parameters:
        idx = [m.param_index(t) for t in ps.targets]
        acts_v = bool(ev[idx].any())
        acts_hm = bool(ehm[idx].any())
        if ps.acts_on == "eta_v":
            acts_v, acts_hm = True, False
        elif ps.acts_on == "eta_hm":
            acts_v, acts_hm = False, True
        elif ps.acts_on == "both":
            acts_v = acts_hm = True
        st = rig.structure()
        kinds = [st.kind(i) for i in idx]
        kind = "state" if "state" in kinds else ("algebraic" if "algebraic" in kinds else
                                                 "output-only")
        info.append({"name": ps.name, "state": bool(state[idx].any()), "kind": kind,
                     "acts_on": [e for e, a in (("eta_v", acts_v), ("eta_hm", acts_hm)) if a],
                     "declared": ps.acts_on})
    n = len(problem.parameters)
    mode = problem.mode
    notes = []
    if mode == "auto":
        if len(effs) == 2:
            A = [i for i in range(n) if "eta_v" in info[i]["acts_on"]]
            B = [i for i in range(n) if i not in A]
            mode = "decomposed" if A and B else "sum"
        else:
            mode = effs[0]
    if mode == "decomposed":
        A = [i for i in range(n) if "eta_v" in info[i]["acts_on"]]
        B = [i for i in range(n) if i not in A]
        if not A or not B:
            notes.append("decomposition not possible (every free parameter acts on eta_v, or "
                         "none does): one stage on eta_v + eta_hm")
            mode = "sum"
        else:
            names = problem.parameters
            stages = [Stage(f"{', '.join(names[i].name for i in A)} against eta_v", A,
                            ["eta_v"]),
                      Stage(f"{', '.join(names[i].name for i in B)} against eta_hm", B,
                            ["eta_hm"])]
            # parameters fitted to eta_v that also act on eta_hm (a gap in a viscous
            # friction term): their eta_hm effect was not seen by the first stage, so all
            # parameters are refined together on both efficiencies from the two stages'
            # result (least squares; every Jacobian column of a friction parameter is a
            # fast-path evaluation)
            cross = [names[i].name for i in A if "eta_hm" in info[i]["acts_on"]]
            joint = getattr(problem, "joint", "auto")
            if joint == "true" or (joint == "auto" and cross):
                stages.append(Stage("all parameters against eta_v + eta_hm (joint "
                                    "refinement)", list(range(n)), ["eta_v", "eta_hm"],
                                    refine_only=True))
                if cross:
                    notes.append(f"{', '.join(cross)} also act on eta_hm (model structure): "
                                 "joint refinement of all parameters after the decomposed "
                                 "stages")
            return stages, info, mode, notes
    if mode in ("sum", "pareto"):
        st = [Stage("all parameters against " + (
            "(eta_v, eta_hm), NSGA-II" if mode == "pareto" else "eta_v + eta_hm"),
            list(range(n)), ["eta_v", "eta_hm"], pareto=mode == "pareto")]
    else:
        st = [Stage(f"all parameters against {mode}", list(range(n)), [mode])]
        for i in range(n):
            if mode not in info[i]["acts_on"]:
                notes.append(f"{problem.parameters[i].name} does not act on {mode} (model "
                             "structure): the data cannot pin it down")
    return st, info, mode, notes


# ====================================================================== the run
@dataclass
class CalibrationResult:
    problem: CalibrationProblem
    out: Path
    level: str
    mode: str
    parameters: list            # ParamSpec
    tracks: list                # per track: {name, points, theta}
    stages: list                # per stage: {name, jobs: [{name, F, theta, refined, ...}]}
    confirmed: dict             # operating index -> result dict (full simulation)
    points: list                # measurement Points (operating index order)
    cal: list                   # operating indices
    val: list
    info: list                  # parameter classification
    spread: list                # per track: {param: {...}}
    stats: dict
    notes: list
    summary: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)
    lookup: object = None

    def theta(self, track=0):
        return np.asarray(self.tracks[track]["theta"], float)

    def values(self, track=0) -> dict:
        """{parameter name: SI value} of a track (the second level has one)."""
        return {ps.name: float(v) for ps, v in zip(self.parameters, self.theta(track))}


def theta_reference(params, rig):
    """Where the reference states are computed: the rig's own values of the free parameters
    (its netlist's, which its author has run), clipped into the bounds."""
    m = rig.model
    out = []
    for ps in params:
        v = float(m.param_values[m.param_index(ps.targets[0])])
        out.append(min(max(v, ps.lower), ps.upper))
    return np.array(out)


def run_problem(problem: CalibrationProblem, out=None, resume=False, scheduler=None,
                workers=None, progress=True, executor_factory=None) -> CalibrationResult:
    """Run the problem (see the module docstring); results and reports in ``out``."""
    t_start = _time.perf_counter()
    out = Path(out or problem.out or Path("out") / "calibration" / problem.name)
    out.mkdir(parents=True, exist_ok=True)
    rig = _make_rig(problem)
    register_rig(rig)
    check_parameters(problem, rig)
    pts, ops, cal, val, effs, notes = _operating_points(problem, rig)
    stages, info, mode, n2 = plan_stages(problem, rig, effs)
    notes += n2
    params = problem.parameters
    ck = Checkpoint(out, problem.digest())
    state = ck.load() if resume else None
    if resume and state is None:
        notes.append("--resume: no checkpoint found, started from the beginning")
    if not resume and ck.path.exists():
        ck.path.unlink()
    theta_mid = theta_reference(params, rig)
    if problem.level == "second":
        tracks = [{"name": "all points", "points": cal, "theta": theta_mid.tolist()}]
    else:
        tracks = [{"name": pts[k].id, "points": [k], "theta": theta_mid.tolist()} for k in cal]
    n_workers = workers if workers is not None else problem.workers
    exf = executor_factory or make_executor
    with exf(n_workers, scheduler, init_worker, (rig.ref, rig.payload())) as (ex, nw):
        E = Evaluator(rig, params, ops, ex, nw, fast_path=problem.fast_path)
        _restore_references(E, state)
        phases = {}
        tph = _time.perf_counter()
        phases["startup_s"] = tph - t_start
        _reference_states(E, theta_mid, pts, len(ops), progress)
        phases["references_s"] = _time.perf_counter() - tph
        fingerprint = rig.payload()["key"]
        if state is not None and state.get("model") not in (None, fingerprint):
            notes.append("the model assembled differently in this process than in the run "
                         "that wrote the checkpoint (another netlist or hydrospice version?): "
                         "the resumed result may differ from an uninterrupted one")
        saved = {"refs": _refs_json(E), "model": fingerprint}
        tracks, stage_results = _run_stages(problem, E, stages, tracks, state, ck, saved, pts,
                                            phases, progress)
        # ---- spread / identifiability
        tph = _time.perf_counter()
        spread = []
        for ti, tr in enumerate(tracks):
            spread.append(parameter_spread(problem, E, tr, stages, stage_results, ti, pts))
        phases["spread_s"] = _time.perf_counter() - tph
        tph = _time.perf_counter()
        confirmed, lookup = _confirm(problem, E, tracks, pts, val, len(ops), progress)
        phases["confirm_s"] = _time.perf_counter() - tph
        stats = E.stats.as_dict()
        stats["phases"] = phases
        stats.update(workers=nw, executor="dask" if scheduler else (
            "in-process" if nw <= 1 else "process pool"),
            wall_s=_time.perf_counter() - t_start)
    result = CalibrationResult(problem, out, problem.level, mode, params, tracks,
                               stage_results, confirmed, pts, cal, val, info, spread, stats,
                               notes, lookup=lookup)
    write_reports(result)
    return result


def _make_rig(problem: CalibrationProblem) -> CalRig:
    """The problem's rig; its errors on ``rig.temperature`` and ``rig.periodic`` point at
    the problem file."""
    try:
        return CalRig(problem.rig)
    except HydrospiceError as exc:
        msg = exc.message if hasattr(exc, "message") else str(exc)
        marks = getattr(problem, "_marks", {})
        for key in ("rig.temperature", "rig.periodic"):
            if msg.startswith(key):
                mk = marks.get(key)
                raise ProblemError(msg, file=problem.file, line=mk[0] if mk else None,
                                   column=mk[1] if mk else None) from None
        raise


def _operating_points(problem: CalibrationProblem, rig: CalRig):
    """``(pts, ops, cal, val, effs, notes)``: the measured points (calibration first, then
    the other validation points), their operating points, the indices of the calibration
    and of the validation points, the efficiencies measured, and notes on the way."""
    ms, cal_pts, val_pts, notes = problem.load_points(rig.mode)
    for e in ms.rejected:
        notes.append(f"rejected: {e}")
    notes += ms.warnings
    if not cal_pts:
        raise ProblemError("no calibration points (check points.calibration and the "
                           "measurement file's rejected rows)", file=problem.file)
    pts = list(cal_pts) + [p for p in val_pts if p not in cal_pts]
    ops = [rig.operating(i, p) for i, p in enumerate(pts)]
    for op in ops:
        notes += op.notes
    cal = list(range(len(cal_pts)))
    val = [i for i, p in enumerate(pts) if p in val_pts]
    effs = [e for e in problem.efficiencies if any(getattr(p, e) is not None for p in cal_pts)]
    if not effs:
        raise ProblemError(f"the calibration points have none of the efficiencies "
                           f"{', '.join(problem.efficiencies)}", file=problem.file)
    return pts, ops, cal, val, effs, notes


def _restore_references(E: Evaluator, state):
    """The reference states of a checkpoint, if it has them."""
    if state is not None and state.get("refs"):
        E.refs = {int(k): Reference(np.asarray(r["xs"]), np.asarray(r["zs"]), r["t_end"],
                                    r["periods"], r["converged"], r.get("error"),
                                    None if r.get("Z") is None else np.asarray(r["Z"]))
                  for k, r in state["refs"].items()}


def _reference_states(E: Evaluator, theta_mid, pts, n_ops, progress):
    """Compute the reference states still missing; a failed one is a ProblemError."""
    if len(E.refs) < n_ops:
        rb = _bar(progress, n_ops, "reference states", "pt")
        E.references(theta_mid, rb)
        if rb is not None:
            rb.close()
    bad = [k for k, r in E.refs.items() if r.error]
    if bad:
        raise ProblemError("the reference simulation failed at " + "; ".join(
            f"{pts[k].file}:{pts[k].line} ({pts[k].label()}): {E.refs[k].error}"
            for k in bad))


def _refs_json(E: Evaluator) -> dict:
    return {k: {"xs": r.xs.tolist(), "zs": r.zs.tolist(), "t_end": r.t_end,
                "periods": r.periods, "converged": r.converged, "error": r.error, "Z": r.Z}
            for k, r in E.refs.items()}


def _run_stages(problem, E, stages, tracks, state, ck, saved, pts, phases, progress):
    """The GA (and refinement) of every stage from the checkpoint's one on, saving a
    checkpoint after every generation and stage. Returns ``(tracks, stage_results)``."""
    params = problem.parameters
    lower = np.array([p.lower for p in params])
    upper = np.array([p.upper for p in params])
    stage_results = []
    start_stage = 0
    jobs = None
    if state is not None:
        start_stage = state["stage"]
        tracks = state["tracks"]
        stage_results = state["stage_results"]
        jobs = state.get("jobs")
    gens = [0 if st.refine_only else problem.generations for st in stages]
    total = sum(gens)
    done_gens = sum(gens[:start_stage]) + (
        max(j.history[-1]["gen"] for j in jobs if j.history) if jobs and any(
            j.history for j in jobs) else 0)
    bar = _bar(progress, total, problem.name, "gen", initial=done_gens)
    for si in range(start_stage, len(stages)):
        stage = stages[si]
        if jobs is None:
            jobs = _stage_jobs(problem, E, stage, si, tracks, lower, upper, pts)

        def save(jobs_, si=si):
            ck.save({"stage": si, "jobs": jobs_, "tracks": tracks,
                     "stage_results": stage_results, **saved})

        t_ga = _time.perf_counter()
        sims0 = E.stats.simulated
        run_jobs(jobs, E, pts, checkpoint=save, progress=bar,
                 label=f"stage {si + 1}/{len(stages)} " if len(stages) > 1 else "")
        phases[f"stage{si + 1}_ga_s"] = _time.perf_counter() - t_ga
        t_ga = _time.perf_counter()
        res = _stage_result(problem, E, stage, jobs, tracks, pts)
        phases[f"stage{si + 1}_refine_s"] = _time.perf_counter() - t_ga
        res["simulations"] = E.stats.simulated - sims0
        stage_results.append(res)
        jobs = None
        ck.save({"stage": si + 1, "jobs": None, "tracks": tracks,
                 "stage_results": stage_results, **saved})
    if bar is not None:
        bar.close()
    return tracks, stage_results


def _stage_jobs(problem, E, stage, si, tracks, lower, upper, pts) -> list:
    """One job per track for stage ``si``: a GA, or (refinement-only stage) its start."""
    jobs = []
    for ti, tr in enumerate(tracks):
        j = Job(f"{tr['name']}: {stage.name}", tr["points"], stage.free,
                np.asarray(tr["theta"], float), lower[stage.free],
                upper[stage.free], stage.effs, stage.pareto,
                seed=problem.seed + 7919 * ti + 104729 * si)
        if stage.refine_only:
            x = j.x_of(j.base)
            F, _ = objectives(E, j, [x], pts)
            j.done = True
            j.result = {"x": x.tolist(), "F": float(F[0].sum()),
                        "theta": j.base.tolist()}
        else:
            j.alg = make_algorithm(j, problem.population, problem.generations)
        jobs.append(j)
    return jobs


def _stage_result(problem, E, stage, jobs, tracks, pts) -> dict:
    """Refine every job of a finished stage; the stage's record (the tracks' parameters
    are set to its result)."""
    params = problem.parameters
    res = {"name": stage.name, "effs": stage.effs, "free": [params[i].name
                                                            for i in stage.free],
           "pareto": stage.pareto, "refine_only": stage.refine_only, "jobs": []}
    for ti, j in enumerate(jobs):
        jr = {"name": j.name, "ga": dict(j.result), "history": j.history,
              "evals": j.evals}
        theta = np.asarray(j.result["theta"], float)
        method = problem.refine
        if stage.refine_only and method == "none":
            method = "least-squares"
        if method != "none":
            rr = refine_job(j, E, pts, method, problem.refine_maxfev)
            jr["refined"] = rr
            if rr["improved"]:
                theta = np.asarray(rr["theta"], float)
        if stage.pareto:
            jr["front"] = front_of(j)
        if j.alg is not None:
            jr["population"] = {"X": [j.theta(x).tolist() for x in j.alg.pop.get("X")],
                                "F": j.alg.pop.get("F").tolist()}
        else:
            jr["population"] = {"X": [j.result["theta"]], "F": [[j.result["F"]]]}
        jr["theta"] = theta.tolist()
        tracks[ti]["theta"] = theta.tolist()
        res["jobs"].append(jr)
    return res


def _confirm(problem, E, tracks, pts, val, n_ops, progress):
    """Confirmation of the reported sets by full simulations (``problem.confirm``) at the
    calibration and validation points, the latter with interpolated sets at the first
    level. Returns ``(confirmed, lookup)`` (the first level's lookup table, else None)."""
    params = problem.parameters
    lookup = None
    confirmed = {}
    if problem.confirm:
        thetas = {}
        if problem.level == "second":
            for k in range(n_ops):
                thetas[k] = tracks[0]["theta"]
        else:
            lookup = make_lookup(tracks, pts, params)
            for tr in tracks:
                thetas[tr["points"][0]] = tr["theta"]
            for k in val:
                if k not in thetas:
                    p = pts[k]
                    v = lookup(abs(p.n_rpm), p.dp / 1e5, p.V_frac)
                    thetas[k] = [v[ps.name] for ps in params]
        cb = _bar(progress, len(thetas), "confirmation", "pt")
        confirmed = E.confirm(thetas, cb)
        if cb is not None:
            cb.close()
        for k, th in thetas.items():
            confirmed[k]["theta"] = list(map(float, th))
    elif problem.level == "first":
        lookup = make_lookup(tracks, pts, params)
    return confirmed, lookup


def _bar(progress, total, desc, unit, initial=0):
    if not progress:
        return None
    return tqdm(total=total, initial=initial, desc=desc, unit=unit, dynamic_ncols=True,
                leave=True)


def make_lookup(tracks, pts, params):
    X = np.array([[abs(pts[t["points"][0]].n_rpm), pts[t["points"][0]].dp / 1e5,
                   pts[t["points"][0]].V_frac] for t in tracks])
    Y = np.array([t["theta"] for t in tracks])
    return LookupTable([p.name for p in params], [p.unit for p in params],
                       {p.name: list(p.targets) for p in params},
                       {p.name: p.target_unit for p in params},
                       [pts[t["points"][0]].id for t in tracks], X, Y)
