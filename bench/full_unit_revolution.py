#!/usr/bin/env python3
"""The full hydro-mechanical bent-axis unit on its motor rig: cost of a build and of one
revolution at periodic state (netlists/sh7v55_motor_rig.yaml, the seed's Fig. 13 point).

    python bench/full_unit_revolution.py [--jit | --no-jit] [--revs N] [--n-rev K] [--rtol R]
                                         [--set KEY=VALUE ...]

Prints ONE JSON object:

* import_s: importing hydrospice and its library (once per process);
* parse_s: reading the YAML netlist and its sub-netlist into a flat circuit;
* flatten_s, structure_s, assemble_s: ``solver.build`` (equations and connection sets,
  structural analysis with index reduction and BLT, CasADi assembly with symbolic
  causalisation); build_s = parse_s + the three;
* compile_s: constructing the SUNDIALS integrator (IDAS: the model has algebraic loops)
  for a one-revolution output grid - CasADi code generation, and gcc with --jit (unless the
  on-disk cache of compiled integrators has it: ``cache`` says "compiled" or "loaded";
  ``--cold`` empties the cache for the run, solver.integrate.make_integrator);
* warmup_s, warmup_revs: integrating from t = 0 to periodic state;
* one_rev_s: ONE revolution from the periodic state with K output points (default 361,
  every degree), the integrator call alone (SUNDIALS, with the algebraic polish at the
  output times); one_rev_total_s adds the evaluation of all outputs on the grid
  (one_rev_total_cpu_s: its process CPU time, less sensitive to a loaded machine);
* per_rev_s: N revolutions (default 5) in one integrator call, divided by N;
* steps_per_rev, states, algebraic, outputs (all named results), solver, rtol;
* mean_torque_Nm, torque_ripple_Nm (max - min over the revolution): a sanity check;
* load_average_1min: the machine's load when the figures were taken.

Timings are the best of 3 repetitions for the revolution figures (a 2-core machine shares
its cores with other work). Rendering the plots or saving results is not included.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
NETLIST = HERE.parent / "netlists" / "sh7v55_motor_rig.yaml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--jit", dest="jit", action="store_true", default=None,
                   help="C-compile the model (gcc), overriding the netlist")
    g.add_argument("--no-jit", dest="jit", action="store_false")
    ap.add_argument("--revs", type=int, default=5, help="revolutions for per_rev_s")
    ap.add_argument("--n-rev", type=int, default=361, help="output points per revolution")
    ap.add_argument("--warmup", type=int, default=2, help="revolutions to periodic state")
    ap.add_argument("--rtol", type=float, default=None)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="netlist override, e.g. unit.arrangement=X")
    ap.add_argument("--cold", action="store_true", help="an empty integrator cache (compile)")
    args = ap.parse_args(argv)
    if args.cold:
        import os
        import tempfile
        os.environ["HYDROSPICE_CACHE"] = tempfile.mkdtemp(prefix="hydrospice-cold-cache-")

    tic = time.perf_counter()
    import hydrospice.library  # noqa: F401
    from hydrospice.solver import build
    from hydrospice.solver.integrate import Integrator
    from hydrospice.solver.netlist import load_netlist
    import_s = time.perf_counter() - tic

    overrides = dict(kv.split("=", 1) for kv in args.set)
    tic = time.perf_counter()
    circuit = load_netlist(NETLIST, overrides=overrides)
    parse_s = time.perf_counter() - tic
    model = build(circuit)
    bt = model.build_times

    s = dict(circuit.simulation)
    if args.jit is not None:
        s["jit"] = bool(args.jit)
    if args.rtol is not None:
        s["rtol"] = s["atol"] = float(args.rtol)
    p = model.params()
    w = float(p[model.param_index("dyno.w0")])
    T = 2 * math.pi / w

    # to periodic state (the rig is periodic from the 2nd revolution: tests/test_full_unit.py)
    tic = time.perf_counter()
    warm = Integrator(model, np.array([0.0, args.warmup * T]), s)
    X, Z, *_ = warm.run(p)
    warmup_s = time.perf_counter() - tic
    x0 = X[:, -1]
    z0 = Z[:, -1] * model.z_nom if Z.size else None
    t0 = args.warmup * T

    # one revolution: compile once, then run from the periodic state
    grid1 = np.linspace(t0, t0 + T, args.n_rev)
    from hydrospice.solver.integrate import CACHE_LOG
    tic = time.perf_counter()
    one = Integrator(model, grid1, s)
    compile_s = time.perf_counter() - tic
    cache = CACHE_LOG[-1] if CACHE_LOG else "plain"
    best, best_total, best_cpu, stats, V = np.inf, np.inf, np.inf, {}, None
    for _ in range(3):
        tic, cpu = time.perf_counter(), time.process_time()
        X1, Z1, Q1, V1, wall, st = one.run(p, x0=x0, z0=z0)
        total, cpu = time.perf_counter() - tic, time.process_time() - cpu
        if wall < best:
            best, stats, V = wall, st, V1
        best_total, best_cpu = min(best_total, total), min(best_cpu, cpu)

    # N revolutions in one call
    gridN = np.linspace(t0, t0 + args.revs * T, (args.n_rev - 1) * args.revs + 1)
    many = Integrator(model, gridN, s)
    bestN = np.inf
    for _ in range(3):
        *_, wallN, stN = many.run(p, x0=x0, z0=z0)
        bestN = min(bestN, wallN)

    M = -V[model.value_names.index("unit.shaft.M_torque")]
    out = {
        "netlist": str(NETLIST.relative_to(HERE.parent)),
        "overrides": overrides,
        "import_s": round(import_s, 3),
        "parse_s": round(parse_s, 3),
        "flatten_s": round(bt["flatten_s"], 3),
        "structure_s": round(bt["structure_s"], 3),
        "assemble_s": round(bt["assemble_s"], 3),
        "build_s": round(parse_s + bt["total_s"], 3),
        "compile_s": round(compile_s, 3),
        "jit": bool(s.get("jit")),
        "cache": cache,
        "warmup_revs": args.warmup,
        "warmup_s": round(warmup_s, 3),
        "one_rev_s": round(best, 4),
        "one_rev_total_s": round(best_total, 4),
        "one_rev_total_cpu_s": round(best_cpu, 4),
        "load_average_1min": round(__import__("os").getloadavg()[0], 2),
        "per_rev_s": round(bestN / args.revs, 4),
        "revs": args.revs,
        "n_out_per_rev": args.n_rev,
        "steps_per_rev": int(stats.get("nsteps", -1)),
        "states": len(model.x),
        "algebraic": len(model.z),
        "outputs": len(model.value_names),
        "solver": one.solver,
        "rtol": s.get("rtol"),
        "mean_torque_Nm": round(float(np.trapezoid(M, grid1) / T), 3),
        "torque_ripple_Nm": round(float(M.max() - M.min()), 3),
        "machine_cpus": __import__("os").cpu_count(),
    }
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
