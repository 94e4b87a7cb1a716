"""Compare a rig with measurements on every measured operating point.

    meas = read_measurements("bench.csv")                 # one row per operating point
    rig = open_rig("rig.yaml")                            # built once; parameters symbolic
    cmp = compare(rig, meas)                              # per-point errors, summaries
    cmp.errors                                            # DataFrame: measured, model, rel. error
    write_compare_report(cmp, "out/compare")              # tables, maps, HTML + JSON

The pieces, each in its own module: measurements are read and validated by
``analysis.measurements`` (the one reader, docs/measurements.md); the rig and the one
definition of an operating point's periodic steady state are ``analysis.rig``; evaluations at
measured points (warm starts, outputs re-evaluated on stored trajectories) are
``analysis.evaluate``; the comparison and its report are ``analysis.comparison`` and
``analysis.report``; synthetic data are ``analysis.synthetic``. This module is where the
``compare`` command finds them.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from hydrospice.ports.errors import HydrospiceError

from .comparison import (Comparison, compare, format_summary, measured_channels,  # noqa: F401
                         write_compare_report)
from .evaluate import RigEvaluator, point_of_row
from .measurements import (CHANNELS, ETAS, Measurements, measurements_from_frame,  # noqa: F401
                           measurements_from_set, read_measurements)
from .measurements import write_frame as write_measurements  # noqa: F401
from .rigspec import Point
from .synthetic import synthesize

__all__ = ["open_rig", "compare", "read_measurements", "synthetic_measurements",
           "evaluate_points", "rig_V_g_max", "write_compare_report", "Comparison"]


def open_rig(netlist, *, spec=None, extra=None, overlays=(), overrides=None, periodic=None,
             n_per_period=None, tol=None, settings=None) -> RigEvaluator:
    """The rig of a netlist (its spec beside it, in it, or ``spec``), ready to evaluate at
    measured points. ``periodic``: settings replacing the spec's; ``n_per_period``, ``tol``
    and ``settings`` ({rtol, atol}) are shorthands for them."""
    per = dict(periodic or {})
    if n_per_period:
        per["n_per_period"] = int(n_per_period)
    if tol:
        per["tol"] = float(tol)
    per.update({k: float(v) for k, v in (settings or {}).items() if k in ("rtol", "atol")})
    return RigEvaluator.from_netlist(netlist, spec=spec, extra=extra, overlays=overlays,
                                     overrides=overrides, periodic=per)


def rig_V_g_max(netlist, overlays=(), overrides=None, spec=None) -> float:
    """Geometric displacement (m^3/rev) of a rig's unit at full displacement (for
    measurement files that give raw flows only)."""
    ev = open_rig(netlist, spec=spec, overlays=overlays, overrides=overrides)
    rig = ev.rig
    pt = Point(1000.0, 100.0, 1.0)
    return float(rig.V_g(rig.params(pt), pt))


def evaluate_points(rig_or_netlist, points, params: dict | None = None, **kw) -> pd.DataFrame:
    """Model outputs (flows, torque, efficiencies) at the operating points ``points`` (a
    Measurements or a DataFrame with n_rpm or w, dp, mode, ...)."""
    ev = rig_or_netlist if isinstance(rig_or_netlist, RigEvaluator) else open_rig(
        rig_or_netlist, **kw)
    pts = points.data if isinstance(points, Measurements) else measurements_from_frame(
        points).data
    return ev.evaluate(pts, params)


def _frame_distortion(extra_error):
    """A distortion written on frames, ``f(out, res)`` changing ``out``'s columns (Q_HP,
    Q_LP, Q_dr, M), applied to one synthetic row."""
    def on_row(row):
        df = pd.DataFrame([row])
        extra_error(df, df)
        for k in ("Q_HP", "Q_LP", "Q_dr", "M"):
            if k in df:
                row[k] = float(df[k].iat[0])
        hi = row["high_port"]
        lo = "A" if hi == "B" else "B"
        row[f"Q_{hi}"], row[f"Q_{lo}"] = row["Q_HP"], row.get("Q_LP", np.nan)
    return on_row


def synthetic_measurements(rig: RigEvaluator, points, params: dict | None = None,
                           noise=0.002, seed=None, extra_error=None) -> Measurements:
    """'Measurements' made by the rig (``analysis.synthetic.synthesize``): its flows and
    torque at ``points`` (a DataFrame as ``Measurements.data``, or a Measurements) with
    relative Gaussian noise ``noise`` on Q_HP, Q_LP, Q_dr and M; the efficiencies are
    computed from the noisy values (as a test bench does). ``extra_error(out, res)``: an
    optional distortion of the raw columns applied before the noise."""
    pts = points.data if isinstance(points, Measurements) else \
        measurements_from_frame(points).data
    ops = [point_of_row(rig.rig, r) for _, r in pts.iterrows()]
    rows = synthesize(rig.rig, ops, params, noise=noise, seed=seed, noise_on="raw",
                      extra_error=_frame_distortion(extra_error) if extra_error else None)
    if len(rows) != len(pts):
        raise HydrospiceError("synthetic measurements: some points failed")
    out = pts.copy().reset_index(drop=True)
    out["p_LP"] = [rig.rig.axes(op)["p_low"] for op in ops]   # the level the data were made at
    out["mode"] = [r["mode"] for r in rows]
    out["high_port"] = [r["high_port"] for r in rows]
    for c in ("Q_HP", "Q_LP", "Q_dr", "M", "eta_v", "eta_hm", "eta_t"):
        out[c] = [r.get(c, np.nan) for r in rows]
    return Measurements(out, [], "synthetic")
