#!/usr/bin/env python3
"""Hydrostatic transmission with the FULL hydro-mechanical bent-axis units
(netlists/fullunit_hst.yaml): the 2 s acceleration transient, wall time and time per
revolution (issue #9; goal: < 30 s on this machine).

    python bench/hst_transient.py [--jit | --no-jit] [--cold] [--t-end T] [--set KEY=VALUE ...]

The drive's frequency ramps 0 -> 1 (0 -> 1000 rpm synchronous) over 0.6 s and is then held:
the variable pump (beta 20 deg, 49 cm^3) accelerates the fixed motor (61 cm^3) and its
flywheel from rest to ~800 rpm; the line pressure peaks at ~310 bar while the flywheel
accelerates and falls to the load's ~100 bar. One integrator call (IDAS, the model's
algebraic loops), outputs every 1 ms (--n-out). The netlist's settings (rtol 1e-6, no JIT)
unless --jit / --set simulation.rtol=... say otherwise.

Prints ONE JSON object: build_s (parse + flatten + structure + assemble), compile_s
(integrator construction: CasADi code generation, gcc with --jit unless the on-disk cache
of compiled integrators has it, ``cache`` says which), run_s (the integrator call with the
output evaluation: the transient itself; integrate_s: the SUNDIALS call alone, without the
algebraic polish and the evaluation of all outputs at the output times),
wall_s = build_s + compile_s + run_s, steps,
revolutions of the pump and of the motor (from their shaft angles), run_s per pump
revolution and per motor revolution, cpu_s (process CPU time of the run: less sensitive
to a loaded machine), states, algebraic, end speeds and peak pressure (sanity), and the
machine's 1-minute load average before and after.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
NETLIST = HERE.parent / "netlists" / "fullunit_hst.yaml"
ACCEL = {"f_cmd.t": "[0, 0.6, 3.0]", "f_cmd.y_data": "[0, 1, 1]"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--jit", dest="jit", action="store_true", default=None,
                   help="C-compile the model (gcc), overriding the netlist (jit: false)")
    g.add_argument("--no-jit", dest="jit", action="store_false")
    ap.add_argument("--cold", action="store_true", help="an empty integrator cache (compile)")
    ap.add_argument("--t-end", type=float, default=2.0, help="simulated time, s")
    ap.add_argument("--n-out", type=int, default=2001, help="output points (default: 1 ms)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="netlist override")
    args = ap.parse_args(argv)
    if args.cold:
        import tempfile
        os.environ["HYDROSPICE_CACHE"] = tempfile.mkdtemp(prefix="hydrospice-cold-cache-")
    load0 = os.getloadavg()[0]

    import hydrospice.library  # noqa: F401
    from hydrospice.solver import build
    from hydrospice.solver.init import initialise
    from hydrospice.solver.integrate import CACHE_LOG, Integrator
    from hydrospice.solver.netlist import load_netlist

    overrides = dict(ACCEL)
    overrides.update(dict(kv.split("=", 1) for kv in args.set))
    tic = time.perf_counter()
    circuit = load_netlist(NETLIST, overrides=overrides)
    model = build(circuit)
    build_s = time.perf_counter() - tic

    s = dict(circuit.simulation)
    if args.jit is not None:
        s["jit"] = bool(args.jit)
    grid = np.linspace(0.0, args.t_end, args.n_out)
    p = model.params()
    tic = time.perf_counter()
    integ = Integrator(model, grid, s)
    compile_s = time.perf_counter() - tic
    cache = CACHE_LOG[-1] if CACHE_LOG else "plain"

    tic, cpu = time.perf_counter(), time.process_time()
    init = initialise(model, p, s.get("init", "fixed"), 0.0)
    X, Z, Q, V, wall, stats = integ.run(p, x0=init.xs0 * model.x_nom,
                                        z0=init.zs0 * model.z_nom if len(model.z) else None)
    run_s, cpu_s = time.perf_counter() - tic, time.process_time() - cpu

    val = lambda n: V[model.value_names.index(n)]                  # noqa: E731
    revs_p = (val("pump.shaft.flange.phi")[-1] - val("pump.shaft.flange.phi")[0]) / (2 * math.pi)
    revs_m = (val("motor.shaft.flange.phi")[-1] - val("motor.shaft.flange.phi")[0]) / (2 * math.pi)
    wall_s = build_s + compile_s + run_s
    out = {
        "netlist": str(NETLIST.relative_to(HERE.parent)),
        "overrides": overrides,
        "t_end_s": args.t_end,
        "jit": bool(s.get("jit")),
        "cache": cache,
        "build_s": round(build_s, 2),
        "compile_s": round(compile_s, 2),
        "run_s": round(run_s, 2),
        "integrate_s": round(wall, 2),
        "wall_s": round(wall_s, 2),
        "cpu_s": round(cpu_s, 2),
        "steps": int(stats.get("nsteps", -1)),
        "revs_pump": round(revs_p, 2),
        "revs_motor": round(revs_m, 2),
        "n_out": len(grid),
        "run_s_per_pump_rev": round(run_s / revs_p, 3),
        "run_s_per_motor_rev": round(run_s / revs_m, 3),
        "states": len(model.x),
        "algebraic": len(model.z),
        "solver": integ.solver,
        "rtol": s.get("rtol"),
        "end_pump_rpm": round(float(val("pump.shaft.flange.w")[-1]) * 30 / math.pi, 1),
        "end_motor_rpm": round(float(val("motor.shaft.flange.w")[-1]) * 30 / math.pi, 1),
        "peak_lineA_bar": round(float(val("lineA.p").max()) / 1e5, 1),
        "goal_wall_s": 30.0,
        "load_average_1min_before": round(load0, 2),
        "load_average_1min_after": round(os.getloadavg()[0], 2),
        "machine_cpus": os.cpu_count(),
    }
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
