"""Synthetic measurements made by a rig (tests, benchmarks, examples): what a bench would
record if the model were the unit.

    rows = synthesize(rig, [Point(1000, 150, 1.0)], {"unit.pgap.h_PC": 18e-6}, noise=0.002)

Each point is the rig's periodic steady state (``Rig.solve``, the definition every analysis
uses) with the parameters ``truth`` set, solved in the order given, each from the last
converged state. A row holds the point as a bench writes it (mode, signed speed, the
pressures at the ports A and B named by the spec's ``meters``, the displacement fraction)
and the unit's flows at its ports (``Q_A``, ``Q_B``: magnitudes), drain ``Q_dr`` and shaft
torque ``M`` with relative Gaussian noise, and the efficiencies:

* ``noise_on="raw"`` (default): the noise is on the flows and the torque, and the
  efficiencies are computed from the noisy values, as a test bench does;
* ``noise_on="efficiencies"``: the noise is on eta_v and eta_hm themselves.

The true values are kept as ``*_true``. ``extra_error(row)``: a distortion applied to the
row's true raw values before the noise (an effect written outside the model).
"""
from __future__ import annotations

import numpy as np

from hydrospice.library.bentaxis import efficiency as eff
from hydrospice.ports.errors import SolverError

from .parallel import ObjectPool
from .rig import Rig
from .rigspec import MapSpec, Point

__all__ = ["synthesize"]


def _ports(rig: Rig, point: Point):
    """(high port, low port) names of a point."""
    meters = rig.spec.map.get("meters") or {}
    hi, lo = meters.get("Q_high", "B"), meters.get("Q_low", "A")
    _, swap, _, _ = rig.quadrant(point)
    return (lo, hi) if swap else (hi, lo)


def _true_row(rig: Rig, point: Point, rec: dict) -> dict:
    si = rec["si"]
    ax = rig.axes(point)
    hi, lo = _ports(rig, point)
    row = {"mode": si["mode"], "n_rpm": point.n, "w": ax["speed"], "V_frac": point.x,
           f"p_{hi}": ax["p_high"], f"p_{lo}": ax["p_low"], "dp": ax["dp"],
           "V_g": si["V_g"], f"Q_{hi}": abs(si["Q_high"]), "M": abs(si["torque"]),
           "dp_ports": si["dp"], "high_port": hi}
    if np.isfinite(si.get("Q_low", np.nan)):
        row[f"Q_{lo}"] = abs(si["Q_low"])
    if np.isfinite(si.get("Q_drain", np.nan)):
        row["Q_dr"] = abs(si["Q_drain"])
    return row


def _efficiencies(row, dp):
    mode, w, V_g = row["mode"], row["w"], row["V_g"]
    return {"eta_v": float(eff.eta_v(mode, row["Q_HP"], w, V_g)),
            "eta_hm": float(eff.eta_hm(mode, row["M"], dp, V_g)),
            "eta_t": float(eff.eta_t(mode, row["Q_HP"], row["M"], w, dp))}


def _solve_cold(payload: dict, point: dict, truth: dict) -> dict:
    """A worker's task: one point from the model's start values (independent of the order
    and of the worker)."""
    rig = _POOL.checkout(payload)
    try:
        pt = Point.from_dict(point)
        return rig.solve(pt, None, p=rig.params(pt, truth))
    finally:
        _POOL.release(payload, rig)


_POOL = ObjectPool(lambda payload: Rig(MapSpec.from_payload(payload)))


def _records(rig, points, truth, warm, executor):
    if executor is not None:
        payload = rig.spec.payload()
        futs = [executor.submit(_solve_cold, payload, pt.to_dict(), truth) for pt in points]
        yield from (f.result() for f in futs)
        return
    start = None
    for pt in points:
        rec = rig.solve(pt, start if warm else None, p=rig.params(pt, truth))
        if rec["converged"]:
            start = {"xs": rec["xs_end"], "zs": rec["zs_end"]}
        yield rec


def synthesize(rig: Rig, points, truth: dict | None = None, *, noise=0.002, seed=None,
               noise_on="raw", extra_error=None, warm=True, executor=None) -> list[dict]:
    """Rows of synthetic measurements (SI) at ``points`` (see the module docstring);
    ``truth``: {parameter: SI value}; ``warm``: each point from the last converged one
    (else from the start values); ``executor``: points solved on it (cold, in parallel)."""
    if noise_on not in ("raw", "efficiencies"):
        raise ValueError(f"noise_on: raw or efficiencies, got {noise_on!r}")
    rng = np.random.default_rng(seed)
    rows = []
    for pt, rec in zip(points, _records(rig, points, truth or {}, warm, executor)):
        if not rec["converged"]:
            raise SolverError(f"synthetic point {pt.key}: "
                              f"{rec.get('error') or 'not periodic'} after {rec['periods']} "
                              "periods")
        row = _true_row(rig, pt, rec)
        row["periods"] = rec["periods"]
        hi, lo = _ports(rig, pt)
        row["Q_HP"], row["Q_LP"] = row[f"Q_{hi}"], row.get(f"Q_{lo}", np.nan)
        if extra_error is not None:      # changes Q_A/Q_B/Q_dr/M (and Q_HP, Q_LP with them)
            extra_error(row)
        true = _efficiencies(row, row["dp_ports"])
        row.update({f"{k}_true": v for k, v in true.items()})
        if noise_on == "raw":
            for k in (f"Q_{hi}", f"Q_{lo}", "Q_dr", "M"):
                if k in row:
                    row[k] = row[k] * (1 + noise * rng.standard_normal())
            row["Q_HP"], row["Q_LP"] = row[f"Q_{hi}"], row.get(f"Q_{lo}", np.nan)
            row.update(_efficiencies(row, row["dp_ports"]))
        else:
            row.update({k: true[k] * (1 + noise * rng.standard_normal())
                        for k in ("eta_v", "eta_hm")})
            row["eta_t"] = row["eta_v"] * row["eta_hm"]
        rows.append(row)
    return rows
