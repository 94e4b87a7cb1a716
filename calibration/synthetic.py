"""Synthetic measurements made by the model itself (tests, benchmarks, examples).

``make_synthetic(map_spec, truth, points, noise=0.002, seed=0)`` simulates the rig of a map
spec with the parameter values ``truth`` ({model parameter: value}, SI or "25 um") at each
operating point (n rpm, dp bar, V_frac[, set]) to periodic convergence, and returns rows of
the measurement format (docs/measurements.md) with the efficiencies multiplied by
(1 + noise * N(0, 1)) (numpy Generator with ``seed``); ``raw=True`` writes the rig's raw
quantities (Q_A, Q_B, Q_dr, M) with that noise instead. ``write_synthetic(path, ...)``
writes the CSV.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .measurements import Point, write_measurements


def make_synthetic(map_spec, truth: dict, points, *, noise=0.002, seed=0, raw=False,
                   p_low=1e5, rtol=1e-8, tol=1e-7, workers=1, set_=None, jit=False):
    from hydrospice.analysis.maps import load_map_spec
    from .executors import make_executor
    from .problem import RigSpec
    from .rig import CalRig, cold_start, init_worker, register_rig, simulate_task
    ms = load_map_spec(map_spec)
    spec = RigSpec(ms.payload(), n_per_period=144, rtol=rtol, atol=rtol, reference_tol=tol,
                   max_periods=60, fixed=dict(truth), jit=bool(jit))
    rig = CalRig(spec)
    register_rig(rig)
    rng = np.random.default_rng(seed)
    mpts = []
    for i, pt in enumerate(points):
        n, dp, x = pt[:3]
        role = pt[3] if len(pt) > 3 else set_
        w = n * np.pi / 30
        mp = Point("<synthetic>", i + 2, f"s{i + 1}", rig.mode, w, dp * 1e5, x,
                   p_A=p_low if rig.mode == "motor" else p_low + dp * 1e5,
                   p_B=p_low + dp * 1e5 if rig.mode == "motor" else p_low, high_port="B",
                   set=role)
        mpts.append(mp)
    ops = [rig.operating(i, p) for i, p in enumerate(mpts)]
    rows = []
    with make_executor(workers, None, init_worker, (rig.ref, rig.payload())) as (ex, _):
        futs = []
        for op in ops:
            xs, zs = cold_start(rig, op.p)
            # an ODE-alone model goes to periodic state with the ODE alone (cheap), then the
            # whole DAE (IDAS) converges from there
            futs.append(ex.submit(simulate_task, rig.ref, op.p, op.T, xs, zs, 0.0, True,
                                  not rig.ode_alone))
        if rig.ode_alone:
            warm = [f.result() for f in futs]
            futs = [ex.submit(simulate_task, rig.ref, op.p, op.T, w.xs_end, w.zs_end, w.t_end,
                              True) if w.error is None else None for op, w in zip(ops, warm)]
            futs = [f if f is not None else _done(w) for f, w in zip(futs, warm)]
        for mp, op, f in zip(mpts, ops, futs):
            tr = f.result()
            if tr.error:
                raise RuntimeError(f"synthetic point {mp.label()}: {tr.error}")
            r = rig.efficiencies(op, tr, op.p)[0]
            row = {"point": mp.id, "mode": mp.mode, "n": mp.w, "p_A": mp.p_A, "p_B": mp.p_B,
                   "V_frac": mp.V_frac, "set": mp.set or ""}
            if raw:
                Q_hp = r["Q_high"] * (1 + noise * rng.standard_normal())
                M = r["torque"] * (1 + noise * rng.standard_normal())
                row.update({"Q_B": abs(Q_hp), "M": abs(M)})
            else:
                row["eta_v"] = r["eta_v"] * (1 + noise * rng.standard_normal())
                row["eta_hm"] = r["eta_hm"] * (1 + noise * rng.standard_normal())
            row["eta_v_true"] = r["eta_v"]
            row["eta_hm_true"] = r["eta_hm"]
            row["converged"] = tr.converged
            rows.append(row)
    V_g_max = rig.map.V_g(ops[0].p, ops[0].map_point) / max(ops[0].point.V_frac, 1e-300)
    return rows, V_g_max


def _done(value):
    import concurrent.futures as cf
    f = cf.Future()
    f.set_result(value)
    return f


def write_synthetic(path, map_spec, truth, points, *, noise=0.002, seed=0, raw=False,
                    comment=None, **kw):
    rows, V_g_max = make_synthetic(map_spec, truth, points, noise=noise, seed=seed, raw=raw,
                                   **kw)
    cols = ["point", "mode", "n [rpm]", "p_A [bar]", "p_B [bar]", "V_frac [%]"]
    cols += ["Q_B [L/min]", "M [N*m]"] if raw else ["eta_v [1]", "eta_hm [1]"]
    if any(r["set"] for r in rows):
        cols.append("set")
    truth_txt = ", ".join(f"{k} = {v}" for k, v in truth.items())
    meta = {"V_g_max": f"{V_g_max * 1e6:.10g} cm^3"} if raw else {}
    text = comment or (f"synthetic measurements made by the model (hydrospice.calibration."
                       f"synthetic): {truth_txt}; noise {noise:g} relative, seed {seed}")
    write_measurements(path, rows, columns=cols, metadata=meta, comment=text)
    return Path(path), rows
