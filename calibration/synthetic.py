"""Synthetic measurements in the calibration's terms: a map spec, truth values and
operating points (n rpm, dp bar, V_frac[, set]) -> rows and a measurement CSV.

``make_synthetic(map_spec, truth, points, noise=0.002, seed=0)`` is ``analysis.synthetic.
synthesize`` (the rig's periodic steady state at each point, ``analysis.rig.Rig.solve``, the
definition every analysis uses) with the periodic tolerances given here, each point from a
cold start; the efficiencies are multiplied by (1 + noise * N(0, 1)) (numpy Generator with
``seed``); ``raw=True`` gives the raw quantities (Q at the high-pressure port, M) with that
noise instead. ``write_synthetic(path, ...)`` writes the CSV (docs/measurements.md).
"""
from __future__ import annotations

import math
from pathlib import Path

from hydrospice.analysis.measurements import write_measurements
from hydrospice.analysis.parallel import make_executor
from hydrospice.analysis.rig import Rig
from hydrospice.analysis.rigspec import Point, load_map_spec
from hydrospice.analysis.synthetic import synthesize
from hydrospice.ports.units import parse_quantity

__all__ = ["make_synthetic", "write_synthetic"]


def _truth_si(rig: Rig, truth: dict) -> dict:
    m = rig.model
    units = {p.name: p.unit for p in m.structure.table.params}
    return {k: parse_quantity(v, units.get(k, "1")) for k, v in (truth or {}).items()}


def make_synthetic(map_spec, truth: dict, points, *, noise=0.002, seed=0, raw=False,
                   p_low=1e5, rtol=1e-8, tol=1e-7, workers=1, set_=None, jit=False):
    """(rows, V_g_max): one row per point with ``point``, ``mode``, ``n`` (rad/s), ``p_A``,
    ``p_B``, ``V_frac``, ``set``, the noisy ``eta_v``/``eta_hm`` (or ``Q_B``/``Q_A``, ``M``
    with ``raw``), ``eta_v_true``, ``eta_hm_true`` and ``converged``."""
    ms = load_map_spec(map_spec)
    ms.map = dict(ms.map)
    ms.map["periodic"] = {**(ms.map.get("periodic") or {}), "tol": tol, "rtol": rtol,
                          "atol": rtol, "jit": bool(jit), "max_periods": 60}
    rig = Rig(ms)
    # the low pressure p_low where the spec's low side is a parameter
    pts = [Point(float(pt[0]), float(pt[1]), float(pt[2]), p_low=float(p_low))
           for pt in points]
    with make_executor(workers) as (ex, n):
        rows = synthesize(rig, pts, _truth_si(rig, truth), noise=noise, seed=seed,
                          noise_on="raw" if raw else "efficiencies", warm=False,
                          executor=ex if n > 1 else None)
    out = []
    for i, (pt, r) in enumerate(zip(points, rows)):
        role = pt[3] if len(pt) > 3 else set_
        row = {"point": f"s{i + 1}", "mode": r["mode"], "n": r["w"], "p_A": r.get("p_A"),
               "p_B": r.get("p_B"), "V_frac": r["V_frac"], "set": role or "",
               "eta_v_true": r["eta_v_true"], "eta_hm_true": r["eta_hm_true"],
               "converged": True}
        if raw:
            row.update({k: r[k] for k in ("Q_A", "Q_B", "M") if k in r})
        else:
            row.update(eta_v=r["eta_v"], eta_hm=r["eta_hm"])
        out.append(row)
    V_g_max = rows[0]["V_g"] / max(rows[0]["V_frac"], 1e-300) if rows else math.nan
    return out, V_g_max


def write_synthetic(path, map_spec, truth, points, *, noise=0.002, seed=0, raw=False,
                    comment=None, **kw):
    rows, V_g_max = make_synthetic(map_spec, truth, points, noise=noise, seed=seed, raw=raw,
                                   **kw)
    cols = ["point", "mode", "n [rpm]", "p_A [bar]", "p_B [bar]", "V_frac [%]"]
    cols += ["Q_A [L/min]", "Q_B [L/min]", "M [N*m]"] if raw else ["eta_v [1]", "eta_hm [1]"]
    if any(r["set"] for r in rows):
        cols.append("set")
    truth_txt = ", ".join(f"{k} = {v}" for k, v in truth.items())
    meta = {"V_g_max": f"{V_g_max * 1e6:.10g} cm^3"} if raw else {}
    text = comment or (f"synthetic measurements made by the model (hydrospice.calibration."
                       f"synthetic): {truth_txt}; noise {noise:g} relative, seed {seed}")
    write_measurements(path, rows, columns=cols, metadata=meta, comment=text)
    return Path(path), rows
