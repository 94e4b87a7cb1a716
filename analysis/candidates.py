"""One candidate effect of a diagnosis: its rig, its screening, its joint re-fit, its scores.

* The candidate's rig (the only place here that touches the rig model): a component
  candidate is one netlist line added to the rig at its 'off' values (the torque losses all
  in one shared model, switched off, evaluated on its stored trajectories; each other one in
  its own model, warm-started from the base's states); a parameter candidate sets an
  existing model parameter free.
* Screening (``screen``): its parameters scanned over their physical range, the base
  parameters following linearly through the baseline's Jacobian (one-parameter effects that
  need integration: a grid and a zoom into the best bracket; torque effects, which need no
  integration: a least-squares fit of their own parameters).
* Joint re-fit (``refine``): the candidate's and the base parameters fitted together,
  warm-started from the screening.
* Scores (``judge``): AIC, BIC, BIC gain over the baseline, reduced chi-square, the
  parameters at the limit of their range, the verdict and the netlist line.
"""
from __future__ import annotations

import fnmatch
import itertools
import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

import numpy as np
from scipy.optimize import lsq_linear

from hydrospice.components import lookup
from hydrospice.ports.errors import HydrospiceError

from .compare import Comparison
from .effects_catalog import Candidate
from .fit import Baseline, FitResult, FreeParam, Problem, chi2_crit, param_unit

if TYPE_CHECKING:     # the rig class is named in one place only: diagnose._rig_factory
    from .evaluate import RigEvaluator

BIC_GAIN = 10.0          # "very strong" evidence (Kass & Raftery 1995)


@dataclass
class Setup:
    """A candidate ready to be fitted: its rig, free parameters, netlist mapping (None for a
    parameter candidate), derived parameter values and screening problem."""
    rig: RigEvaluator
    free: list
    mapping: tuple | None
    derived: dict
    problem: Problem | None = None
    fast: bool = False               # its parameters need no integration


@dataclass
class CandidateResult:
    cand: Candidate
    status: str = "ok"               # ok | not tried | not applicable | failed | no effect
    reason: str = ""
    fit: FitResult | None = None     # the joint fit (refined)
    refined: bool = False
    values: dict = field(default_factory=dict)      # candidate params (label -> SI)
    free: list = field(default_factory=list)        # FreeParam of the candidate
    base_values: dict = field(default_factory=dict)
    rss: float = float("nan")
    n: int = 0
    k: int = 0
    rms: dict = field(default_factory=dict)         # channel -> RMS relative error after
    rms_all: float = float("nan")
    bic: float = float("nan")
    aic: float = float("nan")
    d_bic: float = float("nan")
    chi2_red: float = float("nan")
    cosine: float = float("nan")
    at_limit: list = field(default_factory=list)
    verdict: str = "does not explain it"
    line: str = ""
    comparison: Comparison | None = None
    wall: float = 0.0
    setup: Setup | None = field(default=None, repr=False)
    u_base: np.ndarray | None = field(default=None, repr=False)   # screened base params
    u_cand: np.ndarray | None = field(default=None, repr=False)   # screened candidate params

    @property
    def explains(self):
        return self.verdict == "explains the residual"


# ============================================================================ the candidate's rig
def _cand_name(cand, rig):
    return cand.key if cand.key not in rig.component_names() else "fx_" + cand.key


def _component_spec(cand: Candidate, rig: RigEvaluator):
    """(name, netlist mapping) of a component candidate at its 'off' values."""
    decl = lookup(cand.type).parameters()
    name = _cand_name(cand, rig)
    fixed = cand.fixed(rig) if callable(cand.fixed) else dict(cand.fixed or {})
    spec = {"type": cand.type, **fixed}
    for cp in cand.params:
        if cp.name not in decl:
            raise LookupError(f"{cand.type} has no parameter {cp.name}")
        spec[cp.name] = float(cp.off)
    spec["connect"] = {port: ref.format(unit=rig.unit)
                       for port, ref in (cand.connect or {}).items()}
    return name, spec


@dataclass
class CandidateRigs:
    """The rig models of a diagnosis. ``base``: the rig with every shared candidate switched
    off; ``shared``: key -> (name, netlist mapping) of those; ``unusable``: key -> why a
    candidate cannot be added; ``ctor(extra=None)``: builds a rig model with extra
    components (a candidate's own model)."""
    base: RigEvaluator
    shared: dict
    unusable: dict
    ctor: Callable


def candidate_rigs(cands, ctor) -> CandidateRigs:
    """Every torque-loss candidate whose 'off' values leave the rig exactly as it is goes
    into one model, built once (they are evaluated on its stored trajectories, and leave the
    equations integrated alone: no slower steps); the others get their own model later."""
    plain = ctor()
    shared, unusable = {}, {}
    for cand in cands:
        if cand.kind == "component" and cand.exact_off and cand.acts_on == "eta_hm":
            try:
                shared[cand.key] = _component_spec(cand, plain)
            except (LookupError, HydrospiceError) as e:
                unusable[cand.key] = str(e)
    base = ctor(extra=dict(shared.values())) if shared else plain
    for cand in cands:
        if cand.key in shared:
            base.follow_displacement([f"{shared[cand.key][0]}.{f}" for f in cand.follow])
    return CandidateRigs(base, shared, unusable, ctor)


def _by_type(rig: RigEvaluator, target: str) -> list:
    """A candidate's target pattern: ``{unit}.chambers.V_dead`` (names), or
    ``<TYPE>.PARAM`` - that parameter of every component of the unit whose type matches TYPE
    (``<bentaxis.ValvePlate*>.Cq_max``: the valve plate, whatever the unit file calls it)."""
    if not target.startswith("<"):
        return [target]
    tpat, _, param = target[1:].partition(">.")
    pre = rig.unit + "." if rig.unit else ""
    return [f"{n}.{param}" for n, c in rig.circuit.components.items()
            if n.startswith(pre) and fnmatch.fnmatchcase(c.instance.type_name, tpat)]


def _parameter_free(cand: Candidate, base: RigEvaluator) -> list:
    """The FreeParam of a parameter candidate (existing model parameters set free)."""
    free = []
    for cp in cand.params:
        pats = [t.format(unit=base.unit) for t in (cand.targets or {}).get(cp.name, [])]
        pats = [q for t in pats for q in _by_type(base, t)]
        targets = [p for p in base.model.param_names if any(fnmatch.fnmatchcase(p, t)
                                                           for t in pats)]
        if not targets:
            raise LookupError(f"the model has no parameter {', '.join(pats)}")
        cur = base.param(targets[0])
        si = param_unit(base, targets[0])
        lo, hi = (cp.lo * cur, cp.hi * cur) if cp.rel else (cp.lo, cp.hi)
        off = cur if cp.off is None else (cp.off * cur if cp.rel else cp.off)
        free.append(FreeParam(targets[0], targets, lo, hi, off, cp.scale, cp.unit, si))
    return free


def _setup_candidate(cand: Candidate, rigs: CandidateRigs, baseline) -> Setup:
    """The candidate's rig, free parameters, netlist mapping (None for a parameter candidate)
    and derived parameter values, or raises LookupError with the reason it does not apply."""
    base = rigs.base
    if cand.key in rigs.unusable:
        raise LookupError(rigs.unusable[cand.key])
    if cand.kind == "parameter":
        return Setup(base, _parameter_free(cand, base), None, {})
    decl = lookup(cand.type).parameters()
    if cand.key in rigs.shared:   # already in the model, switched off
        name, spec = rigs.shared[cand.key]
        rig = base
    else:                         # its own model, started from the base's states
        name, spec = _component_spec(cand, base)
        rig = rigs.ctor(extra={name: spec})
        rig.follow_displacement([f"{name}.{f}" for f in cand.follow])
        rig.warm_from(base)
    derived = cand.derived(base, baseline) if callable(cand.derived) else {}
    spec = dict(spec, **derived)
    free = [FreeParam(f"{name}.{cp.name}", [f"{name}.{cp.name}"], cp.lo, cp.hi, cp.off,
                      cp.scale, cp.unit, decl[cp.name].unit) for cp in cand.params]
    return Setup(rig, free, (name, spec), {f"{name}.{k}": float(v) for k, v in derived.items()})


def _needs_no_integration(rig: RigEvaluator, free) -> bool:
    """None of the parameters enters the integrated equations (outputs only)."""
    idx = {rig.model.param_index(t) for fp in free for t in fp.targets}
    return not (idx & (rig.state_params | rig.quad_params))


def _line(cand, mapping, values, free) -> str:
    """The netlist line (or overlay lines) that adds the fitted candidate."""
    if mapping is None:
        return "  ".join(f"{fp.label}: {fp.display(values[fp.label])}" for fp in free) + \
            "    # overlay / --set (or the unit's parameters)"
    name, spec = mapping
    parts = [f"type: {spec['type']}"]
    by_label = {fp.label.split(".", 1)[1]: fp for fp in free}
    for k, v in spec.items():
        if k in ("type", "connect"):
            continue
        if k in by_label:
            fp = by_label[k]
            parts.append(f"{k}: {fp.display(values[fp.label])}")
        elif isinstance(v, float):
            parts.append(f"{k}: {v:.6g}")
        else:
            parts.append(f"{k}: {v}")
    conn = ", ".join(f"{p}: {r}" for p, r in spec["connect"].items())
    parts.append(f"connect: {{{conn}}}")
    return f"{name}: {{{', '.join(parts)}}}"


# ============================================================================ residual algebra
def _linear_base_correction(r, J_b):
    """Residual after the best bounded linear step of the base parameters (Jacobian J_b)."""
    if J_b is None or J_b.size == 0:
        return r, np.zeros(0)
    sol = lsq_linear(J_b, -r, bounds=(-1, 1))
    return r + J_b @ sol.x, sol.x


def _rss_after_base(r, J_b) -> float:
    return float(np.sum(_linear_base_correction(r, J_b)[0] ** 2))


def _signature(r0, r_c, J_b):
    """Signature match: cosine between the negated baseline residual and the change r_c - r0
    that the candidate makes at its fitted parameters, both without the part the base
    parameters can produce (projected out through their Jacobian J_b)."""
    d = r_c - r0
    if J_b is not None and J_b.size:
        Q, _ = np.linalg.qr(J_b)
        d = d - Q @ (Q.T @ d)
        r0 = r0 - Q @ (Q.T @ r0)
    return _cos(-r0, d)


def _cos(a, b):
    na, nb = np.linalg.norm(a), np.linalg.norm(b)
    if na < 1e-300 or nb < 1e-300:
        return 0.0
    return float(np.dot(a, b) / (na * nb))


def _unweight(r, chans, sigma, npts):
    return {c: r[i * npts:(i + 1) * npts] * sigma[c] for i, c in enumerate(chans)}


# ============================================================================ screening
def _scan_points(free_c, n1=5, n2=4):
    """Screening grid of the candidate's normalised parameters (without the 'off' point)."""
    offs = [fp.u(fp.start) for fp in free_c]
    if len(free_c) == 1:
        grid = [(u,) for u in np.linspace(0, 1, n1)]
    else:
        g = np.linspace(0, 1, n2)
        grid = list(itertools.product(g, g))
    return [np.array(g) for g in grid if max(abs(a - b) for a, b in zip(g, offs)) > 1e-6]


def _scan(prob: Problem, fast: bool, fine: bool, J_b):
    """Evaluate the candidate at 'off' and over its grid. Returns (best, tried, spread):
    the best (rss, u, r) after the linear base correction, every point tried (the 'off' one
    last) and the largest change of a weighted residual over the grid. Every point starts
    from the same state and runs the same number of periods as the evaluation at 'off'
    (deterministic differences, no solver noise)."""
    u_off = prob.u_start()
    r_off = prob.fun(u_off)
    off = (_rss_after_base(r_off, J_b), u_off, r_off)
    best, tried = off, []
    for uc in _scan_points(prob.free, n1=6 if fast else (7 if fine else 4)):
        r = prob.fun(uc, jac=True)
        tried.append((_rss_after_base(r, J_b), uc, r))
        if tried[-1][0] < best[0]:
            best = tried[-1]
    spread = max(float(np.max(np.abs(t[2] - r_off))) for t in tried) if tried else 0.0
    return best, tried + [off], spread


def _bracket(rss, us):
    """(lo, hi) around the best of the points ``us`` (sorted) with errors ``rss``. A
    threshold (the filling limit) makes the error flat over part of the range: then the
    bracket is the edge of the flat part next to a change, where it sets in."""
    i = int(np.argmin(rss))
    flat = np.abs(rss - rss[i]) <= 1e-9 * max(rss[i], 1e-300)
    if flat.sum() > 1:
        edges = [j for j in np.nonzero(flat)[0]
                 if (j > 0 and not flat[j - 1]) or (j < len(us) - 1 and not flat[j + 1])]
        i = int(edges[0]) if edges else i
        lo = us[i - 1] if i > 0 and not flat[i - 1] else us[i]
        hi = us[i + 1] if i < len(us) - 1 and not flat[i + 1] else us[i]
        return lo, hi
    return us[max(i - 1, 0)], us[min(i + 1, len(us) - 1)]


def _zoom(prob: Problem, tried: list, fine: bool, J_b):
    """One parameter that needs integration: zoom (twice for a fine scan) into the bracket
    of the best point tried. Returns the best (rss, u, r) of all."""
    tried = list(tried)
    for round_ in range(2 if fine else 1):
        tried.sort(key=lambda t: t[1][0])
        us = np.array([t[1][0] for t in tried])
        lo, hi = _bracket(np.array([t[0] for t in tried]), us)
        if hi - lo < 1e-3:
            break
        for uz in np.linspace(lo, hi, 6 if (fine and round_ == 0) else 5)[1:-1]:
            if np.min(np.abs(us - uz)) < 1e-6:
                continue
            r = prob.fun(np.array([uz]), jac=True)
            tried.append((_rss_after_base(r, J_b), np.array([uz]), r))
    return min(tried, key=lambda t: t[0])


def _best_screened(setup: Setup, fine: bool, J_b):
    """The best (rss, u, r) of the candidate over its range, or None when it cannot move a
    prediction by 1 % of the noise anywhere in its range."""
    prob = setup.problem
    best, tried, spread = _scan(prob, setup.fast, fine, J_b)
    if spread < 0.01:
        return None
    if not setup.fast and len(setup.free) == 1:
        zoomed = _zoom(prob, tried, fine, J_b)
        if zoomed[0] < best[0]:
            best = zoomed
    if setup.fast:   # cheap: a real fit of the candidate's own parameters
        fr = prob.fit(best[1], max_nfev=30)
        best = (_rss_after_base(fr.r, J_b), fr.u, fr.r)
    return best


def _record_screened(cr: CandidateResult, best, bl: Baseline):
    """The screened candidate's values and scores (base parameters linearly corrected)."""
    b, prob, J_b = bl.fit, bl.problem, bl.jac
    uc, r_at = best[1], best[2]
    cr.values = {fp.label: fp.phys(u) for fp, u in zip(cr.free, uc)}
    cr.base_values = {fp.label: b.values[fp.label] for fp in bl.free}
    cr.cosine = _signature(b.r, r_at, J_b)
    r_lin, db = _linear_base_correction(r_at, J_b)
    cr.u_base = np.clip(b.u + db, 0, 1) if len(db) else b.u
    cr.rss, cr.n, cr.k = float(np.sum(r_lin ** 2)), b.n, len(bl.free) + len(cr.free)
    rel_lin = _unweight(r_lin, prob.channels, prob.sigma, len(prob.points))
    cr.rms = {c: float(np.sqrt(np.nanmean(rel_lin[c] ** 2))) for c in prob.channels}
    cr.rms_all = float(np.sqrt(np.nanmean(np.concatenate([rel_lin[c] for c in prob.channels])
                                          ** 2)))
    cr.u_cand = uc


def screen(cand: Candidate, bl: Baseline, rigs: CandidateRigs, log) -> CandidateResult:
    """Screen one candidate: its parameters over their range, the base parameters held at
    the baseline calibration and following linearly through its Jacobian."""
    cr = CandidateResult(cand)
    t0 = time.perf_counter()
    prob0 = bl.problem
    try:
        setup = _setup_candidate(cand, rigs, (prob0.points, bl.initial.pred, prob0.measured))
    except LookupError as e:
        cr.status, cr.reason = "not applicable", str(e)
        return cr
    except HydrospiceError as e:
        cr.status, cr.reason = "failed", str(e)
        return cr
    cr.free = setup.free
    setup.fast = _needs_no_integration(setup.rig, setup.free)
    setup.problem = Problem(setup.rig, prob0.meas, prob0.points, setup.free, prob0.channels,
                            prob0.sigma, fixed={**bl.fit.params, **setup.derived})
    best = _best_screened(setup, cand.scan == "fine", bl.jac)
    if best is None:
        cr.status = "no effect"
        cr.reason = "it does not change the predictions at these points"
        cr.wall = time.perf_counter() - t0
        log(f"screened {cand.key}: no effect at these points")
        return cr
    cr.setup = setup
    _record_screened(cr, best, bl)
    cr.wall = time.perf_counter() - t0
    log(f"screened {cand.key}{' (no integration)' if setup.fast else ''}: RMS "
        f"{cr.rms_all * 100:.3f} % ({cr.wall:.1f} s)")
    return cr


# ============================================================================ joint re-fit
def refine(cr: CandidateResult, bl: Baseline, log):
    """Re-fit the screened candidate jointly with the base parameters (warm-started from the
    screening), and its signature at the values found."""
    t0 = time.perf_counter()
    setup, prob0 = cr.setup, bl.problem
    free_b, free_c = bl.free, setup.free
    probj = Problem(setup.rig, prob0.meas, prob0.points, list(free_b) + list(free_c),
                    prob0.channels, prob0.sigma, fixed=setup.derived)
    fr = probj.fit(np.concatenate([cr.u_base, cr.u_cand]), max_nfev=12)
    cr.fit, cr.refined = fr, True
    cr.values = {fp.label: fr.values[fp.label] for fp in free_c}
    cr.base_values = {fp.label: fr.values[fp.label] for fp in free_b}
    cr.rss, cr.n, cr.k = fr.rss, fr.n, fr.k
    cr.rms = {c: fr.rms([c]) for c in prob0.channels}
    cr.rms_all = fr.rms(prob0.channels)
    # signature: the candidate's own change of the predictions at its fitted values
    r_c = setup.problem.fun(fr.u[len(free_b):])
    cr.cosine = _signature(bl.fit.r, r_c, bl.jac)
    cr.comparison = probj.comparison(fr, f"with {cr.cand.key}")
    cr.wall += time.perf_counter() - t0
    log(f"re-fitted {cr.cand.key}: RMS {cr.rms_all * 100:.3f} % "
        f"({time.perf_counter() - t0:.1f} s, {fr.nfev} evaluations, "
        f"{setup.rig.stats['full']} full point runs so far)")


# ============================================================================ scores
def judge(cr: CandidateResult, bic0: float, baseline_ok: bool):
    """Information criteria, parameters at the limit of their range, verdict and netlist
    line of a fitted candidate (``bic0``: the baseline's BIC)."""
    N = cr.n
    cr.at_limit = []
    cr.bic = N * math.log(max(cr.rss, 1e-300) / N) + cr.k * math.log(N)
    cr.aic = N * math.log(max(cr.rss, 1e-300) / N) + 2 * cr.k
    cr.d_bic = bic0 - cr.bic
    cr.chi2_red = cr.rss / max(N - cr.k, 1)
    crit_c = chi2_crit(N, cr.k)
    for fp in cr.free:
        u = fp.u(cr.values[fp.label])
        u_off = fp.u(fp.start)
        if (u < 0.005 or u > 0.995) and abs(u - u_off) > 0.5:
            cr.at_limit.append(fp.label.split(".")[-1])
    if baseline_ok:
        cr.verdict = "is not needed (the model is at the noise level)"
    elif cr.d_bic >= BIC_GAIN and cr.chi2_red <= crit_c:
        cr.verdict = "explains the residual"
    elif cr.d_bic >= BIC_GAIN:
        cr.verdict = "explains part of it"
    else:
        cr.verdict = "does not explain it"
    cr.line = _line(cr.cand, cr.setup.mapping, cr.values, cr.free)
