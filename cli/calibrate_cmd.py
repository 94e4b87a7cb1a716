"""``hydrospice calibrate``: calibrate gap heights and friction coefficients against measured
efficiencies (the seed's section 7; docs/calibration.md).

    hydrospice calibrate PROBLEM.yaml [--out DIR] [--resume] [--scheduler ADDR]
                                      [--workers N] [--quiet]

PROBLEM.yaml names the rig (a map spec), the measurement CSV, the free parameters with
their bounds, the objective (first or second level) and the GA settings. The run writes a
checkpoint after every generation in DIR (default: the problem's output.dir or
out/calibration/NAME); after an interruption (Ctrl-C, kill -9, a lost machine) the same
command with ``--resume`` continues where it stopped and ends with the result of an
uninterrupted run. ``--workers N``: worker processes (default: the problem's setting, else
all cores; 1: in this process); ``--scheduler ADDR``: a Dask scheduler instead.
"""
from __future__ import annotations

import sys


def add_parser(sub):
    p = sub.add_parser("calibrate", help="calibrate parameters against measured efficiencies "
                                         "(genetic algorithm, first or second level)")
    p.add_argument("problem", help="calibration problem (YAML)")
    p.add_argument("--out", help="output folder (default: output.dir or "
                                 "out/calibration/NAME)")
    p.add_argument("--resume", action="store_true",
                   help="continue from the checkpoint in the output folder")
    p.add_argument("--scheduler", metavar="ADDR", help="Dask scheduler address (tcp://...)")
    p.add_argument("--workers", type=int, help="worker processes (1: in this process)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(fn=cmd_calibrate)
    return p


def cmd_calibrate(args) -> int:
    from pathlib import Path

    from hydrospice.calibration import load_problem
    from hydrospice.calibration.levels import run_problem
    from hydrospice.ports.errors import HydrospiceError
    if args.workers is not None and args.workers < 1:
        raise HydrospiceError(f"--workers must be at least 1, got {args.workers}")
    problem = load_problem(args.problem)
    out = Path(args.out or problem.out or Path("out") / "calibration" / problem.name)
    try:
        res = run_problem(problem, out=out, resume=args.resume, scheduler=args.scheduler,
                          workers=args.workers, progress=not args.quiet)
    except KeyboardInterrupt:
        print(f"interrupted: the checkpoint is in {out}; run the same command with --resume "
              "to continue", file=sys.stderr)
        raise
    print(summary_text(res))
    return 0


def summary_text(res) -> str:
    s = res.summary
    lines = [f"{res.problem.name}: {res.level} level, {res.mode}; "
             f"{len(res.cal)} calibration / {len(res.val)} validation points; "
             f"{res.stats['simulated']} simulations, {res.stats['fast']} fast-path "
             f"evaluations, {res.stats['wall_s']:.1f} s on {res.stats['workers']} worker(s)"]
    for st in res.stages:
        for j in st["jobs"][:8]:
            r = j.get("refined")
            start = "start objective" if st.get("refine_only") else "GA objective"
            lines.append(f"  {j['name']}: {start} {j['ga']['F']:.5g}" + (
                f", {r['method']} {r['F']:.5g} ({r['nfev']} evaluations"
                f"{'' if r['improved'] else ', not better'})" if r else ""))
        if len(st["jobs"]) > 8:
            lines.append(f"  ... {len(st['jobs']) - 8} more points (summary.json)")
    if res.level == "second":
        for name, d in s["parameters"].items():
            sp = ""
            if d.get("std_display") is not None:
                sp = f" +- {d['std_display']:.3g}"
            ident = d.get("identifiable")
            lines.append(f"  {name} = {d['display']}{sp}"
                         + ("" if ident is None else
                            (" (identified)" if ident else " (NOT pinned down by the data)")))
    for role, o in s["confirmed"].items():
        for e, v in o.items():
            lines.append(f"  {role} {e}: max error {v['max_pct']:.3g} %, mean "
                         f"{v['mean_pct']:.3g} % over {v['points']} points")
    for n in res.notes[:20]:
        lines.append(f"  note: {n}")
    lines.append("wrote " + ", ".join(str(v) for v in res.files.values()))
    return "\n".join(lines)
