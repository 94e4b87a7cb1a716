"""Benchmark: the diagnosis over ALL candidates on a 36-point data set (issue 8: < 10 min).

    python bench/diagnose_36.py [--hidden shaft_seal|elastic_gap|...] [--refine 2] [--out DIR]

Data: tests/data/hidden_rig.yaml with a hidden effect (default: shaft seal friction) and a
piston gap of 26 um instead of the model's 25 um, 0.2 % noise; 3 speeds (500, 1500, 2500 rpm)
x 3 pressures (50, 200, 350 bar) x 4 displacements (V/Vmax = 0.4, 0.6, 0.8, 1.0), motor.
The diagnosis re-fits the piston gap with every candidate and tries every candidate
(``prune=False``: also those on an efficiency at the noise level). Prints one JSON object:
wall times (data, diagnosis, report), the winner, its RMS error before / after.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--hidden", default="shaft_seal")
    ap.add_argument("--refine", type=int, default=2)
    ap.add_argument("--n-per-period", type=int, default=24)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    import numpy as np
    import pandas as pd
    from hydrospice.analysis.compare import open_rig, synthetic_measurements
    from hydrospice.analysis.diagnose import diagnose
    from test_diagnose import RIG, hidden_effect
    pts = pd.DataFrame([dict(mode="motor", n_rpm=n, dp=dp * 1e5, V_frac=v)
                        for v in (0.4, 0.6, 0.8, 1.0) for n in (500, 1500, 2500)
                        for dp in (50, 200, 350)])
    t0 = time.perf_counter()
    extra, truth = hidden_effect(a.hidden, np.random.default_rng(8), pts)
    name = "hidden"
    follow = {"effects.PressureLoadFriction", "effects.BearingFriction",
              "effects.IncompleteFilling"}
    rig = open_rig(RIG, extra={name: extra}, overrides={"unit.pgap.h_PC": "26 um"},
                   n_per_period=a.n_per_period)
    if extra["type"] in follow:
        rig.follow_displacement([f"{name}.beta"])
    meas = synthetic_measurements(rig, pts, noise=0.002, seed=8)
    t1 = time.perf_counter()
    d = diagnose(RIG, meas, free=["unit.pgap.h_PC"], noise=0.002, refine=a.refine, prune=False,
                 n_per_period=a.n_per_period, log=lambda m: print(m, file=sys.stderr))
    t2 = time.perf_counter()
    if a.out:
        d.write(a.out)
    t3 = time.perf_counter()
    print(json.dumps({
        "points": len(meas), "hidden": a.hidden, "truth": truth,
        "data_s": round(t1 - t0, 1), "diagnosis_s": round(t2 - t1, 1),
        "report_s": round(t3 - t2, 1), "winner": d.best.cand.key if d.best else None,
        "explains": bool(d.best and d.best.explains),
        "rms_before": d.baseline.rms(d.channels), "rms_after": d.best.rms_all if d.best else None,
        "candidates_tried": sum(r.status == "ok" for r in d.results),
        "verdict": d.verdict}, indent=1))


if __name__ == "__main__":
    main()
