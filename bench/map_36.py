#!/usr/bin/env python3
"""Benchmark: operating maps of the full hydro-mechanical SH7V55-like motor.

    python bench/map_36.py [NETLIST] [--points 36|144] [--workers N] [--scheduler ADDR]
                           [--jit | --no-jit] [--cold] [--out DIR]

NETLIST: a rig netlist with a map spec (default netlists/sh7v55_motor_rig.yaml, the seed's
Fig. 14 rig with the full hydro-mechanical unit; its spec netlists/sh7v55_motor_rig_map.yaml
maps the dynamometer speed, the supply pressure and the bent-axis angle). ``--points 36``
(default): the full-displacement map, 6 speeds (250-2000 rpm) x 6 pressure differences
(25-225 bar); ``--points 144``: the same at 25, 50, 75 and 100 % displacement. Every point is
run to periodic steady state (one revolution per period, tol 1e-5 on the cycle means) with
hydrospice.analysis.maps.run_map on all cores (a process pool; each worker builds the model
and loads or compiles the integrator once), in a fresh folder unless --out is given (then a
rerun resumes from its checkpoint).

The C-compiled integrator comes from the on-disk cache (solver.integrate.make_integrator,
``$HYDROSPICE_CACHE``, default ~/.cache/hydrospice/jit). ``--cold``: an empty cache folder
for this run, so the figure includes the gcc compilation (paid once per machine and model
structure); without it the cache is used as found (``cache`` in the output says which).

Prints ONE JSON object: wall_s (run_map from the pool's start to the last point: worker
start-up, model builds, loading or compiling included), points_per_s, cores_used,
cores_available, load_average (1/5/15 min before and after: the machine is shared),
s_per_point_mean (wall of one point on its worker), cpu_s_per_point_mean (its process CPU
time: less sensitive to other jobs on the machine), revolutions_per_point (min/mean/max:
the counted periods plus the settle fraction before them, periodic.settle),
s_per_revolution and cpu_s_per_revolution, steps_per_revolution, startup_s (until the first
point starts), parallel_speedup (sum of point walls / wall_s), converged, failed (with their
errors), build_s (the parent's model build to check the spec), results at 1000 rpm / 150
bar, eta ranges, and the settings.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT = HERE.parent / "netlists" / "sh7v55_motor_rig.yaml"
SPEEDS = [250, 500, 750, 1000, 1500, 2000]
DPS = [25, 50, 100, 150, 200, 225]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("netlist", nargs="?", default=str(DEFAULT))
    ap.add_argument("--points", type=int, choices=(36, 144), default=36)
    ap.add_argument("--workers", type=int, default=None, help="default: all cores")
    ap.add_argument("--scheduler", default=None, help="Dask scheduler address")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--jit", dest="jit", action="store_true", default=None)
    g.add_argument("--no-jit", dest="jit", action="store_false")
    ap.add_argument("--cold", action="store_true", help="empty integrator cache (compile)")
    ap.add_argument("--out", default=None, help="keep results (and the checkpoint) here")
    args = ap.parse_args(argv)

    load_before = os.getloadavg()
    cold_dir = None
    if args.cold:
        cold_dir = tempfile.TemporaryDirectory(prefix="hydrospice-cold-cache-")
        os.environ["HYDROSPICE_CACHE"] = cold_dir.name       # workers inherit it
    import numpy as np
    from hydrospice.analysis.maps import Grid, Point, Rig, load_map_spec, run_map
    from hydrospice.analysis.parallel import cores as _cores
    from hydrospice.solver.integrate import cache_dir, integrator_key  # noqa: F401
    overrides = {} if args.jit is None else {"simulation.jit": str(bool(args.jit)).lower()}
    tic = time.perf_counter()
    spec = load_map_spec(args.netlist, overrides=overrides)
    if args.jit is not None:
        spec.map.setdefault("periodic", {})["jit"] = bool(args.jit)
    rig = Rig(spec)
    build_s = time.perf_counter() - tic
    disp = [1.0] if args.points == 36 else [0.25, 0.5, 0.75, 1.0]
    grid = Grid.parse({"speed": SPEEDS, "dp": DPS, "displacement": disp})
    cd = cache_dir()
    cached_before = sorted(p.name for p in cd.glob("*.casadi")) if cd else []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out) if args.out else Path(tmp)
        t_run = time.time()
        res = run_map(spec, grid, out, workers=args.workers, scheduler=args.scheduler,
                      progress=False, rig=rig)
        if args.out:
            res.save(out)
    load_after = os.getloadavg()
    cached_after = sorted(p.name for p in cd.glob("*.casadi")) if cd else []
    recs = [res.record(pt) for pt in grid.points()]
    walls = np.array([r["wall"] for r in recs])
    cpus = np.array([r.get("cpu", np.nan) for r in recs])
    per_rev = 1.0 if rig.periodic["period"] == "revolution" else 1.0 / (rig.n_p or 1)
    revs = np.array([(r["periods"] + r.get("settle", 0.0)) * per_rev for r in recs])
    steps = np.array([r.get("steps", 0) for r in recs])
    ok = [r for r in recs if r["converged"]]
    began = [r["began"] for r in recs if "began" in r]
    first = min(began) - t_run if began else float("nan")
    ref = res.record(Point(1000, 150, 1.0))
    s = res.stats

    def rng(k):
        v = [r["values"][k] for r in ok if k in r["values"]]
        return [round(float(min(v)), 5), round(float(max(v)), 5)] if v else None

    out = {
        "netlist": str(Path(args.netlist).name), "points": grid.size,
        "wall_s": round(s["wall_s"], 2), "points_per_s": round(grid.size / s["wall_s"], 2),
        "cores_used": s["workers"], "cores_available": _cores(), "executor": s["executor"],
        "load_average_before": [round(v, 2) for v in load_before],
        "load_average_after": [round(v, 2) for v in load_after],
        "cache": ("cold (empty cache: compiled)" if args.cold else
                  ("warm (integrator loaded from the cache)" if set(cached_after) <=
                   set(cached_before) and cached_before else "compiled into the cache"))
        if rig.periodic["jit"] else "no jit",
        "computed": s["computed"], "skipped": s["skipped"],
        "s_per_point_mean": round(float(np.mean(walls)), 3),
        "cpu_s_per_point_mean": round(float(np.nanmean(cpus)), 3),
        "revolutions_per_point": {"min": float(revs.min()), "mean": round(float(revs.mean()), 2),
                                  "max": float(revs.max())},
        "s_per_revolution": round(float(walls.sum() / revs.sum()), 4),
        "cpu_s_per_revolution": round(float(np.nansum(cpus) / revs.sum()), 4),
        "steps_per_revolution": round(float(steps.sum() / revs.sum()), 0),
        "startup_s": round(first, 2),
        "parallel_speedup": round(float(walls.sum()) / s["wall_s"], 2),
        "converged": len(ok), "failed": len(res.failed),
        "failures": {r["key"]: (r.get("error") or f"not converged in {r['periods']} periods")
                     for r in res.failed},
        "build_s": round(build_s, 2),
        "eta_v_range": rng("eta_v"), "eta_hm_range": rng("eta_hm"), "eta_t_range": rng("eta_t"),
        "points_eta_hm_above_1": sum(1 for r in ok if r["values"].get("eta_hm", 0) > 1),
        "points_eta_v_above_1": sum(1 for r in ok if r["values"].get("eta_v", 0) > 1),
        "at_1000rpm_150bar": {k: round(ref["values"].get(k), 5) for k in
                              ("Q_high", "Q_drain", "torque", "eta_v", "eta_hm", "eta_t",
                               "torque_ripple", "flow_ripple") if k in ref["values"]}
        if ref and ref["values"] else None,
        "settings": {k: rig.periodic[k] for k in ("period", "tol", "n_per_period", "rtol",
                                                   "atol", "jit", "means", "floor",
                                                   "quad_err_con", "settle")},
    }
    print(json.dumps(out))
    if cold_dir is not None:
        cold_dir.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
