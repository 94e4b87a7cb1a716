"""Least-squares fitting of a rig model's parameters to measurements.

    free = parse_free(["unit.pgap.h_PC", "shaft_seal.T0=0:3"], rig)
    prob = Problem(rig, meas, points, free, ["eta_v", "eta_hm"], {"eta_v": 2e-3, "eta_hm": 2e-3})
    fr = prob.fit(prob.u_start())        # FitResult: values, predictions, residuals, BIC, ...

The residuals are the relative errors (model / measured - 1) of the chosen channels divided
by the measurement noise sigma; the free parameters are normalised to u in [0, 1] over their
physical range (linear or logarithmic). ``recalibrate`` is the one-call re-calibration of
``hydrospice compare --fit``; ``fit_baseline`` the first step of ``hydrospice diagnose``.
The rig is reached only through ``parse_free`` / ``param_unit`` (its parameters) and
``Problem`` (its displacement and ``evaluate``).
"""
from __future__ import annotations

import difflib
import fnmatch
import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.stats import chi2

from hydrospice.ports.errors import HydrospiceError
from hydrospice.ports.units import convert, parse_quantity

from .compare import CHANNELS, Comparison, Measurements, measured_channels

if TYPE_CHECKING:     # the rig class is named in one place only: diagnose._rig_factory
    from .evaluate import RigEvaluator

FD_STEP = 0.02           # finite-difference step in the normalised parameter space [0, 1]
FAILED_RESIDUAL = 1e3    # weighted residual of a point whose integration failed
DEFAULT_NOISE = 0.002    # relative measurement noise of a channel without a stated one


# ============================================================================ free parameters
@dataclass
class FreeParam:
    """A fitted parameter: the model parameters ``targets`` (tied, same value), physical
    range [lo, hi] (SI), linear or logarithmic normalisation to u in [0, 1]."""
    label: str
    targets: list
    lo: float
    hi: float
    start: float
    scale: str = "lin"
    unit: str = "1"          # display unit
    si_unit: str = "1"

    def __post_init__(self):
        if not self.hi > self.lo:
            raise HydrospiceError(f"{self.label}: empty range [{self.lo:g}, {self.hi:g}]")
        if self.scale == "log" and self.lo <= 0:
            self.scale = "lin"

    def phys(self, u):
        u = min(max(float(u), 0.0), 1.0)
        if self.scale == "log":
            return self.lo * (self.hi / self.lo) ** u
        return self.lo + u * (self.hi - self.lo)

    def u(self, v):
        v = min(max(float(v), self.lo), self.hi)
        if self.scale == "log":
            return math.log(v / self.lo) / math.log(self.hi / self.lo)
        return (v - self.lo) / (self.hi - self.lo)

    def display(self, v) -> str:
        if abs(v) < 1e-9 * (self.hi - self.lo):
            v = 0.0
        return fmt_quantity(v, self.si_unit, self.unit)


def fmt_quantity(v, si_unit, unit) -> str:
    try:
        x = convert(float(v), si_unit, unit) if unit not in ("1", "") else float(v)
    except Exception:
        x, unit = float(v), si_unit
    return f"{x:.4g}" + ("" if unit in ("1", "") else f" {unit}")


def param_unit(rig, model_param) -> str:
    """SI unit of a model parameter, from its component's declaration ('1' if unknown)."""
    comp, pname = model_param.rsplit(".", 1)
    spec = rig.circuit.components.get(comp)
    if spec is None:
        return "1"
    decl = spec.instance.parameters().get(pname)
    return decl.unit if decl is not None else "1"


def parse_free(specs, rig) -> list[FreeParam]:
    """``NAME`` or ``NAME=LO:HI`` (engineering units: ``unit.pgap.h_PC=15 um:40 um``); NAME may
    be a glob over the model's parameters (``unit.gap_*.h_CV``: all set to one value).
    Default range: half to twice the current value (logarithmic)."""
    out = []
    for s in specs or ():
        if isinstance(s, FreeParam):
            out.append(s)
            continue
        name, _, rng = str(s).partition("=")
        name = name.strip()
        targets = [p for p in rig.model.param_names if fnmatch.fnmatchcase(p, name)]
        if not targets:
            close = difflib.get_close_matches(name, rig.model.param_names, n=3)
            raise HydrospiceError(f"free parameter {name!r}: no such model parameter" +
                                  (f"; did you mean {', '.join(close)}?" if close else ""))
        si = param_unit(rig, targets[0])
        cur = rig.param(targets[0])
        if rng:
            a, _, b = rng.partition(":")
            lo, hi = parse_quantity(a.strip(), si), parse_quantity(b.strip(), si)
            scale = "log" if lo > 0 and hi / lo > 5 else "lin"
        else:
            if cur <= 0:
                raise HydrospiceError(f"free parameter {name!r} is {cur:g}: give its range as "
                                      f"{name}=LO:HI")
            lo, hi, scale = cur / 2, cur * 2, "log"
        disp = {"m": "um" if cur < 1e-3 else "mm", "m^3": "cm^3", "Pa": "bar"}.get(si, si)
        out.append(FreeParam(name, targets, lo, hi, cur, scale, disp, si))
    return out


# ============================================================================ channels, noise
def measured_names(meas: Measurements) -> set:
    """The channels the measurements have (with eta_v / eta_hm where Q_HP / M are)."""
    d = meas.data
    have = set(c for c in d.columns if d[c].notna().any())
    out = set(have)
    if "Q_HP" in have:
        out.add("eta_v")
    if "M" in have:
        out.add("eta_hm")
    return out


def default_channels(meas: Measurements, channels=None) -> list:
    """``channels``, or eta_v, eta_hm and Q_dr where measured."""
    return channels or [c for c in ("eta_v", "eta_hm", "Q_dr") if c in measured_names(meas)]


def noise_sigma(noise, channels) -> dict:
    """{channel: relative noise} from a number or a {channel: number} mapping."""
    return {c: float(noise.get(c, DEFAULT_NOISE)) if isinstance(noise, dict) else float(noise)
            for c in channels}


def chi2_crit(N, k, q=0.99):
    """The ``q`` quantile of chi-square(N - k) / (N - k): the largest reduced chi-square of a
    residual at the noise level."""
    dof = max(N - k, 1)
    return float(chi2.ppf(q, dof) / dof)


# ============================================================================ the fit problem
@dataclass
class FitResult:
    u: np.ndarray
    values: dict                 # label -> SI value
    params: dict                 # model parameter -> SI value (with the fixed ones)
    pred: pd.DataFrame
    r: np.ndarray                # weighted residual vector
    rel: pd.DataFrame            # relative errors per channel
    k: int
    nfev: int = 0
    jac: np.ndarray | None = None
    wall: float = 0.0
    problem: "Problem | None" = field(default=None, repr=False)   # set by ``recalibrate``

    @property
    def n(self):
        return int(np.isfinite(self.r).sum())

    @property
    def rss(self):
        return float(np.nansum(self.r ** 2))

    def bic(self, k=None):
        k = self.k if k is None else k
        return self.n * math.log(max(self.rss, 1e-300) / self.n) + k * math.log(self.n)

    def aic(self, k=None):
        k = self.k if k is None else k
        return self.n * math.log(max(self.rss, 1e-300) / self.n) + 2 * k

    @property
    def chi2_red(self):
        return self.rss / max(self.n - self.k, 1)

    def rms(self, channels=None) -> float:
        e = self.rel[channels or list(self.rel.columns)].to_numpy()
        return float(np.sqrt(np.nanmean(e ** 2)))


def _displacements(rig: RigEvaluator, points: pd.DataFrame) -> np.ndarray:
    """The rig's geometric displacement at every point (its own plate angle)."""
    return np.array([rig.V_g(pt) for _, pt in points.iterrows()])


class Problem:
    """Weighted relative residuals (model / measured - 1) / sigma of a rig against
    measurements, as a function of the normalised free parameters u in [0, 1]."""

    def __init__(self, rig: RigEvaluator, meas: Measurements, points: pd.DataFrame, free,
                 channels, sigma: dict, fixed: dict | None = None):
        self.rig, self.meas, self.points = rig, meas, points
        self.free = list(free)
        self.channels = list(channels)
        self.sigma = sigma
        self.fixed = dict(fixed or {})
        self.measured = measured_channels(meas, _displacements(rig, points))
        missing = [c for c in self.channels if c not in self.measured]
        if missing:
            raise HydrospiceError(f"channels {missing} are not measured")
        self._last = None
        self.nfev = 0

    def u_start(self) -> np.ndarray:
        """The normalised start values of the free parameters."""
        return np.array([fp.u(fp.start) for fp in self.free])

    def params(self, u) -> dict:
        p = dict(self.fixed)
        for fp, ui in zip(self.free, u):
            for t in fp.targets:
                p[t] = fp.phys(ui)
        return p

    def predict(self, u, jac=False) -> pd.DataFrame:
        self.nfev += 1
        return self.rig.evaluate(self.points, self.params(u), jac=jac)

    def rel(self, pred) -> pd.DataFrame:
        return pd.DataFrame({c: pred[c] / self.measured[c] - 1 for c in self.channels})

    def weighted(self, rel: pd.DataFrame) -> np.ndarray:
        r = np.concatenate([rel[c].to_numpy() / self.sigma[c] for c in self.channels])
        bad = ~np.isfinite(r)
        meas_ok = np.concatenate([self.measured[c].notna().to_numpy() for c in self.channels])
        r[bad & meas_ok] = FAILED_RESIDUAL
        r[~meas_ok] = 0.0
        return r

    def fun(self, u, jac=False):
        u = np.asarray(u, float)
        pred = self.predict(u, jac=jac)
        rel = self.rel(pred)
        r = self.weighted(rel)
        if not jac:
            self._last = (u.copy(), pred, rel, r)
        return r

    def jacobian(self, u):
        u = np.asarray(u, float)
        if self._last is None or not np.array_equal(self._last[0], u):
            self.fun(u)
        r0 = self._last[3]
        J = np.zeros((len(r0), len(u)))
        for j in range(len(u)):
            h = FD_STEP if u[j] + FD_STEP <= 1 else -FD_STEP
            uj = u.copy()
            uj[j] += h
            J[:, j] = (self.fun(uj, jac=True) - r0) / h
        return J

    def result(self, u, jac=None, nfev=0, wall=0.0) -> FitResult:
        u = np.asarray(u, float)
        if self._last is None or not np.array_equal(self._last[0], u):
            self.fun(u)
        _, pred, rel, r = self._last
        vals = {fp.label: fp.phys(ui) for fp, ui in zip(self.free, u)}
        return FitResult(u.copy(), vals, self.params(u), pred, r.copy(), rel, len(self.free),
                         nfev, jac, wall)

    def fit(self, u0, max_nfev=20, ftol=1e-2, xtol=1e-3) -> FitResult:
        """Local least squares (trust-region reflective, bounds [0, 1]) from u0. ftol 1e-2:
        the residual sum of squares is needed to 1 % (0.3 in BIC), no better."""
        t0 = time.perf_counter()
        # off the bounds: TRF's first trust radius is |u0|, and a start on a bound is
        # typically an effect switched off (u = 0)
        u0 = np.clip(np.asarray(u0, float), 0.01, 0.99)
        if not self.free:
            return self.result(u0, wall=time.perf_counter() - t0)
        n0 = self.nfev
        sol = least_squares(self.fun, u0, jac=self.jacobian, bounds=(0, 1), method="trf",
                            x_scale=1.0, ftol=ftol, xtol=xtol, gtol=1e-8, max_nfev=max_nfev)
        # the last evaluation may be a rejected trial: re-evaluate at the solution
        return self.result(sol.x, jac=sol.jac, nfev=self.nfev - n0, wall=time.perf_counter() - t0)

    def comparison(self, fr: FitResult, label) -> Comparison:
        """The Comparison (every measured channel, per point) of a fit of this problem."""
        chans = [c for c in CHANNELS if c in self.measured and self.measured[c].notna().any()]
        err = pd.DataFrame({c: fr.pred[c] / self.measured[c] - 1 for c in chans})
        return Comparison(self.points, fr.pred, self.measured, err, chans, 0.01, label,
                          {k: float(v) for k, v in fr.params.items()})


# ============================================================================ the baseline
@dataclass
class Baseline:
    """The model as given (``initial``) and re-fitted over the base parameters (``fit``):
    what every candidate effect of a diagnosis is measured against."""
    problem: Problem
    initial: FitResult
    fit: FitResult
    jac: np.ndarray | None       # d(weighted residual) / du of the base parameters at the fit
    crit: float                  # reduced chi-square at the noise level (99 % quantile)

    @property
    def ok(self) -> bool:
        """The re-fitted model agrees with the measurements within the noise."""
        return self.fit.chi2_red <= self.crit

    @property
    def free(self) -> list:
        return self.problem.free


def fit_baseline(rig: RigEvaluator, meas: Measurements, points: pd.DataFrame, free, channels,
                 sigma, max_nfev=10) -> Baseline:
    """The model as given and its local least-squares re-fit over ``free`` (FreeParam)."""
    prob = Problem(rig, meas, points, free, channels, sigma)
    u0 = prob.u_start()
    initial = prob.result(u0)
    fit = prob.fit(u0, max_nfev=max_nfev) if prob.free else initial
    jac = fit.jac if fit.jac is not None else (prob.jacobian(fit.u) if prob.free else None)
    return Baseline(prob, initial, fit, jac, chi2_crit(fit.n, fit.k))


# ============================================================================ re-calibration
def recalibrate(rig: RigEvaluator, meas: Measurements, free, *, noise=DEFAULT_NOISE, channels=None,
                points=None, max_nfev=25) -> FitResult:
    """Local least-squares re-calibration of ``free`` (``parse_free`` strings or FreeParam)
    against the measurements, warm-started from the rig's current values."""
    free = parse_free(free, rig)
    chans = default_channels(meas, channels)
    sigma = noise_sigma(noise, chans)
    pts = meas.data if points is None else points
    prob = Problem(rig, meas, pts, free, chans, sigma)
    fr = prob.fit(prob.u_start(), max_nfev=max_nfev)
    fr.problem = prob
    return fr


def comparison_of(fr: FitResult, label) -> Comparison:
    """The Comparison of a re-calibration result (``recalibrate``)."""
    return fr.problem.comparison(fr, label)
