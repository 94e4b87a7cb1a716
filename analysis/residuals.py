"""Where the model fails: the structure of the residual over the operating map.

Each channel's relative error (model / measured - 1) is fitted with one or two physical
regressors of the normalised speed n and pressure difference dp (1, n, dp, 1/n, 1/dp, n dp,
dp/n, n/dp, n^2/dp, dp^2/n; the viscosity, the mode and the displacement when they vary
between the points); subsets of one or two terms are compared by BIC, and the chosen terms
are read back as the absolute loss they stand for (a relative eta_hm error ~ n/dp is a torque
loss ~ n, a relative eta_v error ~ dp/n is a leakage ~ dp).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .fit import DEFAULT_NOISE, chi2_crit

_TERMS = {   # key -> (function of normalised n, dp, mu; label)
    "1": (lambda n, d, mu: np.ones_like(n), "1"),
    "n": (lambda n, d, mu: n, "n"),
    "dp": (lambda n, d, mu: d, "dp"),
    "1/n": (lambda n, d, mu: 1 / n, "1/n"),
    "1/dp": (lambda n, d, mu: 1 / d, "1/dp"),
    "n*dp": (lambda n, d, mu: n * d, "n dp"),
    "dp/n": (lambda n, d, mu: d / n, "dp/n"),
    "n/dp": (lambda n, d, mu: n / d, "n/dp"),
    "n2/dp": (lambda n, d, mu: n * n / d, "n^2/dp"),
    "dp2/n": (lambda n, d, mu: d * d / n, "dp^2/n"),
}
#: absolute loss each relative-error term stands for: eta_hm error x M_th (~dp) = torque loss,
#: eta_v error x Q_th (~n) = flow loss
_HM_WORDS = {
    "1/dp": "a constant torque loss (independent of speed and pressure)",
    "n/dp": "a torque loss proportional to speed, independent of pressure",
    "n2/dp": "a torque loss growing with the square of speed, independent of pressure",
    "1": "a torque loss proportional to the pressure load, independent of speed",
    "n": "a torque loss growing with speed and pressure (~ n dp)",
    "dp": "a torque loss growing with the square of pressure",
    "1/n": "a torque loss proportional to pressure that falls with speed (~ dp / n)",
    "dp/n": "a torque loss ~ dp^2 / n",
    "n*dp": "a torque loss ~ n dp^2",
    "dp2/n": "a torque loss ~ dp^3 / n",
    "mu": "a loss that follows the viscosity",
    "pump": "a difference between pump and motor operation",
    "1/V": "a torque loss that does not scale with the displacement (~ dp, not dp V)",
    "V": "a torque loss growing faster than the displacement",
}
_V_WORDS = {
    "dp/n": "a leakage proportional to pressure, independent of speed (a laminar gap)",
    "dp2/n": "a leakage growing faster than pressure (~ dp^2), independent of speed",
    "1": "a flow loss proportional to speed, independent of pressure",
    "dp": "a flow loss proportional to speed and pressure (~ n dp: compression)",
    "n": "a flow loss growing with the square of speed",
    "1/n": "a constant flow loss",
    "1/dp": "a flow loss ~ n / dp",
    "n/dp": "a flow loss ~ n^2 / dp",
    "n2/dp": "a flow loss ~ n^3 / dp",
    "n*dp": "a flow loss ~ n^2 dp",
    "mu": "a loss that follows the viscosity",
    "pump": "a difference between pump and motor operation",
    "1/V": "a flow loss that does not scale with the displacement (a leakage)",
    "V": "a flow loss growing faster than the displacement",
}


@dataclass
class ChannelStructure:
    channel: str
    rms: float
    mean: float
    terms: list                 # chosen term keys
    coef: list                  # their coefficients (relative error units)
    r2: float
    above_noise: bool
    speed: str                  # grows | falls | independent
    pressure: str
    words: str


def _regressors(points, extra=True):
    n = np.abs(points["n_rpm"].to_numpy(float))
    d = points["dp"].to_numpy(float)
    n = n / n.max()
    d = d / d.max()
    mu = points["mu"].to_numpy(float) if "mu" in points else np.full(len(n), np.nan)
    X = {k: f(n, d, mu) for k, (f, _) in _TERMS.items()}
    if extra and np.isfinite(mu).all() and np.ptp(mu) > 1e-3 * np.nanmax(mu):
        X["mu"] = mu / np.nanmax(mu)
    modes = points["mode"].to_numpy()
    if extra and len(set(modes)) > 1:
        X["pump"] = (modes == "pump").astype(float)
    vf = points["V_frac"].to_numpy(float) if "V_frac" in points else np.full(len(n), np.nan)
    if extra and np.isfinite(vf).all() and np.ptp(vf) > 1e-6:
        X["1/V"] = 1 / vf
        X["V"] = vf
    return X, n, d


def residual_structure(points: pd.DataFrame, rel: pd.DataFrame, channels, sigma) -> list:
    """Fit each channel's relative error with one or two physical regressors (BIC) and say
    in words which dependence dominates and which absolute loss it stands for."""
    X, n, d = _regressors(points)
    out = []
    for c in channels:
        y = rel[c].to_numpy(float)
        ok = np.isfinite(y)
        y_ok = y[ok]
        N = int(ok.sum())
        rms = float(np.sqrt(np.mean(y_ok ** 2))) if N else float("nan")
        mean = float(np.mean(y_ok)) if N else float("nan")
        sig = sigma.get(c, DEFAULT_NOISE)
        above = bool(N and np.sum((y_ok / sig) ** 2) / N > chi2_crit(N, 0))
        combo, coef, rss = _best_terms(X, ok, y_ok, sig)
        tss = float(np.sum(y_ok ** 2))
        r2 = 1 - rss / tss if tss > 0 else 0.0
        const = {k: float(np.median(X[k][ok])) for k in combo if k not in _TERMS}

        def fitted(nn, dd):   # along n and dp; the other regressors at their median
            return np.zeros_like(nn) + sum(
                cf * (_TERMS[k][0](nn, dd, np.ones_like(nn)) if k in _TERMS else const[k])
                for k, cf in zip(combo, coef))
        speed, pressure = _trend(fitted, n, d)
        words = _words(c, combo, coef, mean, rms, r2, above, speed, pressure, sig)
        out.append(ChannelStructure(c, rms, mean, list(combo), [float(x) for x in coef], r2,
                                    above, speed, pressure, words))
    return out


def _best_terms(X, ok, y_ok, sig):
    """(terms, coefficients, RSS) of the simplest good description of y_ok by the regressors
    X (rows ``ok``): the best single term by BIC if it leaves only noise, the best pair only
    when it is clearly better (BIC lower by more than 6, "strong")."""
    N = len(y_ok)
    best = {}
    for size in (1, 2):
        for combo in itertools.combinations(list(X), size):
            A = np.column_stack([X[k][ok] for k in combo])
            coef, *_ = np.linalg.lstsq(A, y_ok, rcond=None)
            rss = float(np.sum((A @ coef - y_ok) ** 2))
            bic = N * math.log(max(rss, 1e-30) / N) + size * math.log(N) if N > size else 1e9
            if size not in best or bic < best[size][0] - 1e-9:
                best[size] = (bic, combo, coef, rss)
    one, two = best[1], best.get(2)
    if two is None or one[3] / sig ** 2 <= chi2_crit(N, 1) * max(N - 1, 1) \
            or two[0] > one[0] - 6.0:
        return one[1:]
    return two[1:]


def _trend(fitted, n, d):
    """How |fitted relative error| changes over the measured speed and pressure ranges."""
    nm, dm = np.median(n), np.median(d)
    res = []
    for lo, hi, fixed, along_n in ((n.min(), n.max(), dm, True), (d.min(), d.max(), nm, False)):
        if hi - lo < 1e-9:
            res.append("not varied")
            continue
        a = np.array([lo]), np.array([hi])
        f0 = fitted(a[0], np.array([fixed])) if along_n else fitted(np.array([fixed]), a[0])
        f1 = fitted(a[1], np.array([fixed])) if along_n else fitted(np.array([fixed]), a[1])
        f0, f1 = float(np.abs(f0)[0]), float(np.abs(f1)[0])
        scale = max(f0, f1, 1e-12)
        if abs(f1 - f0) < 0.2 * scale:
            res.append("independent")
        else:
            res.append("grows" if f1 > f0 else "falls")
    return res[0], res[1]


def _words(c, combo, coef, mean, rms, r2, above, speed, pressure, sig):
    if not above:
        return (f"The error of {c} (RMS {rms * 100:.2f} %) is at the noise level "
                f"({sig * 100:.2g} %): nothing to explain there.")
    sign = "too high (the model misses a loss)" if mean > 0 else \
        "too low (the model's losses are too large)"
    dep = []
    if speed != "not varied":
        dep.append({"grows": "grows with speed", "falls": "falls with speed",
                    "independent": "is independent of speed"}[speed])
    if pressure != "not varied":
        dep.append({"grows": "grows with pressure", "falls": "falls with pressure",
                    "independent": "is independent of pressure"}[pressure])
    book = _HM_WORDS if c in ("eta_hm", "M") else _V_WORDS if c in ("eta_v", "Q_HP", "Q_LP") \
        else {}
    contrib = sorted(zip(combo, coef), key=lambda kc: -abs(kc[1]))
    phys = [book.get(k) for k, _ in contrib if book.get(k)]
    form = " + ".join(f"{cf * 100:+.3g} % x {_TERMS[k][1] if k in _TERMS else k}"
                      for k, cf in zip(combo, coef))
    head = (f"The model's {c} is {sign} by {abs(mean) * 100:.2f} % on average (RMS "
            f"{rms * 100:.2f} %)")
    if abs(mean) < 0.3 * rms:
        head = (f"The model's {c} is off by RMS {rms * 100:.2f} % with both signs (mean "
                f"{mean * 100:+.2f} %)")
    if r2 < 0.5:
        return (head + f"; no simple dependence on speed and pressure describes it (the best "
                f"one or two of 1, n, dp, 1/n, 1/dp, n dp, dp/n, n/dp, n^2/dp, dp^2/n explain "
                f"only R^2 = {r2:.2f} of it): the error changes irregularly over the map, "
                "unlike a physical loss law.")
    s = head + (f"; the error {' and '.join(dep)} (best fit {form}, normalised n and dp, "
                f"R^2 = {r2:.2f})")
    if phys:
        s += ": " + phys[0] + (f", plus {phys[1]}" if len(phys) > 1 else "")
    return s + "."
