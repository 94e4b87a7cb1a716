#!/usr/bin/env python3
"""Issue 7's performance target: second-level calibration of 8 parameters on 9 points x 4
displacements of the full hydro-mechanical SH7V55-like motor rig in under 5 minutes on this
2-core machine.

    python bench/calibration_sh7v55.py [--data CSV] [--out DIR] [--workers 2]
                                       [--population 8] [--generations 5] [--refine 40]

1. Synthetic measurements (not timed): the rig (netlists/sh7v55_motor_rig.yaml with its map
   spec) simulated with known parameter values (TRUTH) to periodic convergence at 36
   calibration points - 3 speeds x 3 pressure differences x 4 displacements, the seed's
   reduced grid - and 12 validation points outside it, efficiencies with 0.2 % relative
   noise (``calibration.synthetic``). ``--data`` reuses a file written by an earlier run
   (only valid while the model is unchanged: regenerate after any model change).
2. The calibration (timed): ``hydrospice calibrate PROBLEM.yaml --workers N --quiet`` in a
   subprocess, exactly what a user runs - 8 free parameters: the gaps h_PC, h_CV, h_SJ, the
   frictions f_cb_vp (block / valve plate, the sealing face's mixed friction), f_pi_cb,
   f_pi_sh, C_d, f_roll: the seed's eight. mode auto decomposes (gaps against eta_v, the
   ODE integrated alone; frictions against eta_hm on the stored trajectories, Newton
   re-solve of the mechanics; then - the gaps also act on eta_hm - a joint least-squares
   refinement of all 8), GA + least squares per stage, every optimum confirmed by full IDAS
   simulations at all 48 points.

Prints ONE JSON object: wall and CPU time of the calibration (the command's process and its
workers), the load average before and after, the phases, simulations and fast-path
evaluations, the recovered parameters against the truth, the confirmed errors at the
calibration and validation points, the identifiability, and ``target_met`` (wall < 300 s).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
MAP = ROOT / "netlists" / "sh7v55_motor_rig_map.yaml"
#: the synthetic unit: model parameter -> value (a free parameter writes all its targets)
TRUTH = {"unit.pgap.h_PC": "18 um", "unit.pistons.h_pi_cb": "18 um",
         "unit.gap_A.h_CV": "13 um", "unit.gap_B.h_CV": "13 um", "unit.block.h_CV": "13 um",
         "unit.bjgap.h_SJ": "8 um", "unit.pistons.f_pi_cb": 0.09, "unit.pistons.f_pi_sh": 0.06,
         "unit.pistons.C_d": 1.4, "unit.shaft.f_roll": 0.7, "unit.block.f_cb_vp": 0.01}
PARAMS = {
    "h_PC": ("[unit.pgap.h_PC, unit.pistons.h_pi_cb]", "seed"),
    "h_CV": ("[unit.gap_A.h_CV, unit.gap_B.h_CV, unit.block.h_CV]", "seed"),
    "h_SJ": ("unit.bjgap.h_SJ", "seed"),
    "f_pi_cb": ("unit.pistons.f_pi_cb", "seed"),
    "f_pi_sh": ("unit.pistons.f_pi_sh", "seed"),
    "C_d": ("unit.pistons.C_d", "seed"),
    "f_roll": ("unit.shaft.f_roll", "seed"),
    "f_cb_vp": ("unit.block.f_cb_vp", "seed"),
}
CAL = [(n, dp, x) for n in (500, 1000, 1500) for dp in (50, 150, 225)
       for x in (0.25, 0.5, 0.75, 1.0)]
VAL = [(n, dp, x) for n in (250, 750, 2000) for dp in (100, 200) for x in (0.5, 1.0)]
NOISE = 2e-3


def load1():
    try:
        return os.getloadavg()[0]
    except OSError:          # pragma: no cover
        return None


def make_data(path: Path, workers: int):
    from hydrospice.calibration.synthetic import write_synthetic
    pts = [p + ("calibration",) for p in CAL] + [p + ("validation",) for p in VAL]
    t = time.perf_counter()
    write_synthetic(path, MAP, TRUTH, pts, noise=NOISE, seed=3, workers=workers, rtol=1e-7,
                    tol=1e-6, jit=True)
    return time.perf_counter() - t


def write_problem(d: Path, data: Path, out: Path, a) -> Path:
    lines = ["name: sh7v55_8_parameters_36_points",
             "rig:",
             f"  map: {MAP}",
             # reference_tol 1e-4: at rtol 1e-6 the cycle means of the small flows (25 %
             # displacement, 50 bar) scatter by 1e-5..1e-4 from period to period (integrator
             # noise, not a transient), so 1e-5 would run every such point to max_periods
             "  periodic: {n_per_period: 144, settle_periods: 0, rtol: 1.0e-6, atol: 1.0e-6, "
             "reference_tol: 1.0e-4, jit: true}",
             f"measurements: {data}",
             "points: {calibration: csv, validation: csv}",
             "parameters:"]
    lines += [f"  {k}: {{targets: {t}, bounds: {b}}}" for k, (t, b) in PARAMS.items()]
    lines += ["objective: {level: second, mode: auto}",
              f"optimizer: {{algorithm: ga, population: {a.population}, generations: "
              f"{a.generations}, seed: 1, refine: least-squares, refine_maxfev: {a.refine}}}",
              f"output: {{dir: {out}, plots: true}}"]
    p = d / "problem.yaml"
    p.write_text("\n".join(lines) + "\n")
    return p


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, help="reuse this synthetic measurement file")
    ap.add_argument("--out", type=Path, help="output folder (default: a temporary one)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--population", type=int, default=8)
    ap.add_argument("--generations", type=int, default=5)
    ap.add_argument("--refine", type=int, default=40,
                    help="least-squares residual evaluations per stage (a Jacobian: n)")
    a = ap.parse_args(argv)
    import hydrospice.library  # noqa: F401
    from hydrospice.ports.units import parse_quantity
    res = {"command": " ".join(["python", "bench/calibration_sh7v55.py"] + (argv or sys.argv[1:])),
           "points": {"calibration": len(CAL), "validation": len(VAL)},
           "parameters": len(PARAMS), "cores": os.cpu_count()}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        out = a.out or tmp / "out"
        data = a.data
        if data is None or not data.exists():
            data = data or tmp / "sh7v55_synthetic.csv"
            res["data_generation_s"] = make_data(data, a.workers)
        prob = write_problem(tmp, data, out, a)
        cmd = [sys.executable, "-m", "hydrospice.cli.main", "calibrate", str(prob), "--out",
               str(out), "--workers", str(a.workers), "--quiet"]
        res["load_before"] = load1()
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        res["load_after"] = load1()
        res["wall_s"] = wall
        res["cpu_s"] = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        res["target_s"] = 300.0
        res["target_met"] = bool(proc.returncode == 0 and wall < 300.0)
        if proc.returncode != 0:
            res["error"] = proc.stderr[-3000:]
            print(json.dumps(res, indent=1))
            return 1
        s = json.loads((out / "summary.json").read_text())
        st = s.get("stats", {})
        res["phases_s"] = st.get("phases")
        res["simulations"] = st.get("simulated")
        res["fast_path_evaluations"] = st.get("fast")
        res["stages"] = [{"name": x["name"], "simulations": x.get("simulations")}
                         for x in s.get("stages", [])]
        rec = {}
        for name, d in s["parameters"].items():
            tgt = PARAMS[name][0].strip("[]").split(",")[0].strip()
            true = parse_quantity(TRUTH[tgt], "1") if isinstance(TRUTH[tgt], (int, float)) \
                else parse_quantity(TRUTH[tgt], "m")
            rec[name] = {"value": d["value"], "truth": true, "display": d["display"],
                         "kind": d.get("kind"), "std": d.get("std"),
                         "identifiable": d.get("identifiable")}
        res["recovered"] = rec
        res["confirmed"] = s["confirmed"]
        res["noise_pct"] = 100 * NOISE
        res["cli_summary"] = proc.stdout.strip().splitlines()[:30]
    print(json.dumps(res, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
