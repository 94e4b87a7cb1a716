"""Which physical effect does the model miss? Residual structure, candidate effects, ranking.

    d = diagnose("rig.yaml", read_measurements("bench.csv"), free=["unit.pgap.h_PC"])
    print(d.text())                     # ranked table, one plain sentence per candidate
    d.write("out/diagnose")             # plots (PNG + SVG), report.html, report.json

1. Baseline (``analysis.fit``). The rig model is compared with the measurements on every
   point; the parameters named in ``free`` (the current calibration, e.g. gap heights) are
   re-fitted by local least squares (scipy.optimize.least_squares, warm-started from the
   netlist's values), so that "before" is the best the model can do as it is.
2. Residual structure (``analysis.residuals``). The relative errors of eta_v and eta_hm (and
   of the drain) are fitted against simple physical regressors (1, n, dp, 1/n, 1/dp, n dp,
   dp/n, n/dp, n^2/dp, dp^2/n, the viscosity and the mode when they vary); subsets of one or
   two terms are compared by BIC, and the chosen terms are read back as the absolute loss
   they stand for (a relative eta_hm error ~ n/dp is a torque loss ~ n, ...).
3. Candidates (``analysis.effects_catalog``, ``analysis.candidates``). Each candidate is
   added to the rig (one netlist line) or its parameter set free; its one or two parameters
   are scanned over their physical range (screening: the base parameters follow linearly
   through the baseline's Jacobian), then the best ones are re-fitted together with the free
   base parameters (warm-started from the baseline calibration). Reported per candidate: the
   parameters found, the RMS relative error before and after, AIC and BIC (N ln(RSS/N) +
   k ln N, N residuals, k free parameters), and the signature match: the cosine between the
   (negated) baseline residual and the change of the predictions that the candidate makes at
   its fitted parameters.
4. Verdict. A candidate *explains* the residual when its BIC gain over the baseline is at
   least ``BIC_GAIN`` (10: "very strong" evidence, Kass & Raftery 1995) and its remaining
   weighted residual is at the noise level (reduced chi-square below its 99 % quantile,
   chi2.ppf(0.99, N - k) / (N - k), with the stated measurement noise). It explains *part*
   of it with the BIC gain alone. When no candidate explains it the answer says so ("none of
   the candidates explains the residual") and still describes the residual.

This module is the sequence of these steps; the result, its text, report and plots are
``analysis.diagnosis.Diagnosis``. The names of the steps' modules are importable from here.
"""
from __future__ import annotations

import time

from hydrospice.ports.errors import HydrospiceError

from .candidates import BIC_GAIN, CandidateResult, CandidateRigs, candidate_rigs, judge, screen
from .candidates import refine as refine_candidate
from .compare import Measurements, open_rig
from .evaluate import RigEvaluator
from .diagnosis import Diagnosis
from .effects_catalog import catalog as load_catalog
from .fit import (DEFAULT_NOISE, FAILED_RESIDUAL, FD_STEP, Baseline, FitResult, FreeParam,
                  Problem, comparison_of, default_channels, fit_baseline, fmt_quantity,
                  noise_sigma, parse_free, recalibrate)
from .residuals import ChannelStructure, residual_structure

__all__ = ["diagnose", "recalibrate", "comparison_of", "residual_structure", "parse_free",
           "fmt_quantity", "Diagnosis", "CandidateResult", "ChannelStructure", "FitResult",
           "FreeParam", "Problem", "BIC_GAIN", "TIE_BIC", "FD_STEP", "FAILED_RESIDUAL"]

TIE_BIC = 2.0            # candidates within this of the best are indistinguishable


def diagnose(netlist, meas: Measurements, *, free=(), noise=DEFAULT_NOISE, channels=None,
             candidates=None, plugins=(), refine=2, prune=True, overlays=(), overrides=None,
             spec=None, periodic=None, n_per_period=None, settings=None,
             log=None) -> Diagnosis:
    """Diagnose which effect the rig model misses against ``meas`` (see the module
    docstring). ``free``: base parameters re-fitted with every candidate (``parse_free``);
    ``noise``: relative measurement noise (a number, or {channel: number}); ``channels``:
    default eta_v, eta_hm and Q_dr where measured; ``candidates``: catalog keys (default all);
    ``plugins``: user files with candidate components; ``refine``: how many of the best
    screened candidates are re-fitted jointly with the base parameters (the torque-only
    candidates, which cost no integration, are always fitted on their own parameters; the
    best one is always re-fitted); ``prune``: candidates that act on an efficiency whose error
    is at the noise level are not tried (reported as such). ``spec``: the rig spec file (else
    found beside the netlist, or derived from it: ``analysis.rigspec``); ``periodic``,
    ``n_per_period``, ``settings`` ({rtol, atol}): periodic settings replacing the spec's."""
    t_start = time.perf_counter()
    log = _timed(log, t_start)
    ctor = _rig_factory(netlist, overlays=overlays, overrides=overrides, spec=spec,
                        periodic=periodic, n_per_period=n_per_period, settings=settings)
    cands = load_catalog(candidates, plugins)
    rigs = candidate_rigs(cands, ctor)
    chans = default_channels(meas, channels)
    if not chans:
        raise HydrospiceError("no channel to diagnose (need eta_v, eta_hm or their raw flows "
                              "and torque)")
    sigma = noise_sigma(noise, chans)
    bl, structure, before = _baseline(rigs.base, meas, free, chans, sigma, log)
    results = _screen_all(cands, bl, structure, rigs, prune, log)
    _refine_best(results, refine, bl, log)
    best, ties = _rank(results, refine, bl, log)
    after = best.comparison if best is not None else None
    verdict = _verdict(bl, results, best, ties, structure)
    return Diagnosis(meas, chans, sigma, bl.initial, bl.fit, bl.free, structure, results,
                     bl.ok, bl.crit, verdict, best, ties, before, after,
                     time.perf_counter() - t_start, str(netlist))


# ============================================================================ the steps
def _timed(log, t_start):
    """``log`` (or nothing) with the time since the start in front of every message."""
    _log = log or (lambda *a: None)

    def timed(msg):
        _log(f"[{time.perf_counter() - t_start:6.1f} s] {msg}")
    return timed


def _rig_factory(netlist, **kw):
    """``ctor(extra=None)``: the rig of ``netlist`` with extra components (the one place a
    diagnosis builds rigs: ``analysis.evaluate.RigEvaluator``)."""
    def ctor(extra=None):
        return open_rig(netlist, extra=extra, **kw)
    return ctor


def _baseline(base: RigEvaluator, meas: Measurements, free, chans, sigma, log):
    """Step 1 and 2: the model as given and re-fitted over ``free``; the structure of its
    residual; its comparison with the measurements ("before")."""
    log(f"baseline: {len(meas)} points")
    points = meas.data
    bl = fit_baseline(base, meas, points, parse_free(free, base), chans, sigma)
    structure = residual_structure(points, bl.fit.rel, chans, sigma)
    before = bl.problem.comparison(bl.fit, "before")
    log(f"baseline RMS {bl.fit.rms(chans) * 100:.3f} %, chi2_red {bl.fit.chi2_red:.2f} "
        f"({bl.fit.nfev} evaluations)")
    return bl, structure, before


def _not_tried(cand, bl: Baseline, above: set, prune: bool) -> CandidateResult | None:
    """A candidate pruned because it acts on an efficiency whose error is at the noise
    level (``above``: the channels above it), or None."""
    chans = set(bl.problem.channels)
    looks_at = {"eta_v": {"eta_v", "Q_dr", "Q_HP", "Q_LP"},
                "eta_hm": {"eta_hm", "M"}}.get(cand.acts_on, chans)
    if prune and not bl.ok and not (looks_at & above) and looks_at & chans:
        return CandidateResult(cand, status="not tried", reason=(
            f"it acts on {cand.acts_on}, whose error is at the noise level"))
    return None


def _screen_all(cands, bl: Baseline, structure, rigs: CandidateRigs, prune: bool,
                log) -> list:
    """Step 3a: every candidate screened on its own, or pruned."""
    above = {s.channel for s in structure if s.above_noise}
    results = []
    for cand in cands:
        pruned = _not_tried(cand, bl, above, prune)
        results.append(pruned if pruned is not None
                       else screen(cand, bl, rigs, log))
    return results


def _refine_best(results, refine, bl: Baseline, log):
    """Step 3b: the ``refine`` best screened candidates re-fitted jointly with the base
    parameters."""
    ok = sorted([r for r in results if r.status == "ok"], key=lambda r: r.rss)
    for cr in ok[:max(0, int(refine))]:
        refine_candidate(cr, bl, log)


def _rank_key(r):
    return r.status != "ok", r.bic if r.status == "ok" else 0


def _rank(results, refine, bl: Baseline, log):
    """Step 4: scores and verdicts of every fitted candidate, ``results`` sorted by BIC (the
    winner always has the joint fit: its line, the after-plots). Returns (best, ties)."""
    bic0 = bl.fit.bic()
    for cr in results:
        if cr.status == "ok":
            judge(cr, bic0, bl.ok)
    while True:
        results.sort(key=_rank_key)
        okr = [r for r in results if r.status == "ok"]
        if not okr or okr[0].refined or refine <= 0:
            break
        refine_candidate(okr[0], bl, log)
        judge(okr[0], bic0, bl.ok)
    results.sort(key=_rank_key)
    okr = [r for r in results if r.status == "ok"]
    best = okr[0] if okr else None
    ties = [r for r in okr[1:] if best is not None and best.explains and r.explains
            and r.bic - best.bic < TIE_BIC]
    return best, ties


def _verdict(bl: Baseline, results, best, ties, structure) -> str:
    """Step 5: the verdict in words."""
    b, chans = bl.fit, bl.problem.channels
    okr = [r for r in results if r.status == "ok"]
    if bl.ok:
        return (f"The model agrees with the measurements within the noise (reduced "
                f"chi-square {b.chi2_red:.2f} <= {bl.crit:.2f}): no effect is missing.")
    if best is not None and best.explains:
        verdict = (f"Most likely missing: {best.cand.title}. Adding it makes the RMS error fall "
                   f"from {b.rms(chans) * 100:.2f} % to {best.rms_all * 100:.2f} % "
                   f"(noise level), BIC gain {best.d_bic:.1f}, signature match "
                   f"{best.cosine:.2f}.")
        also = [r for r in okr[1:] if r.explains and r not in ties]
        if also:
            verdict += (" Also down to the noise level, but less likely: " + ", ".join(
                f"{r.cand.title} (BIC higher by {r.bic - best.bic:.1f})" for r in also) + ".")
        if ties:
            verdict += (" With these data it cannot be told apart from: "
                        + ", ".join(r.cand.title for r in ties)
                        + " (a wider pressure or speed range, another viscosity or the drain "
                          "flow would separate them).")
        return verdict
    verdict = "None of the candidates explains the residual."
    if best is not None and best.verdict == "explains part of it":
        verdict += (f" The best, {best.cand.title}, explains part of it (RMS "
                    f"{b.rms(chans) * 100:.2f} % -> {best.rms_all * 100:.2f} %, BIC "
                    f"gain {best.d_bic:.1f}) but leaves an error above the noise: another "
                    "effect is missing as well.")
    elif best is not None:
        frac = max(0.0, 1 - best.rms_all / max(b.rms(chans), 1e-12))
        verdict += (f" The best, {best.cand.title}, removes only {frac * 100:.0f} % of the "
                    "RMS error.")
    desc = [s.words for s in structure if s.above_noise]
    if desc:
        verdict += " The residual: " + " ".join(desc)
    return verdict
