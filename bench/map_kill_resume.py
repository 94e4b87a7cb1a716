#!/usr/bin/env python3
"""Kill a map run mid-way (SIGKILL, no clean-up), start it again: the same table, no point
computed twice (issue 6), on the full hydro-mechanical SH7V55-like motor.

    python bench/map_kill_resume.py [--kill-at K | --after S] [--points 36|144] [NETLIST]

1. ``hydrospice map NETLIST --grid ... --out A`` uninterrupted (the reference);
2. the same into folder B, killed with SIGKILL once K points are in its checkpoint (default:
   a third of the points; ``--after S``: after S seconds instead); its worker processes
   (their pids are in the checkpoint records) must end by themselves (they watch their
   parent);
3. the same command into B again: it resumes.

Prints ONE JSON object: points, done_before_kill, computed_after_resume, duplicates (keys
found twice in the checkpoint: must be 0), orphan_workers (workers of the killed run still
alive 5 s after the kill: must be 0), max_abs_diff (the resumed table against the
reference, every numeric column but the timing: must be 0), walls.
"""
from __future__ import annotations

import argparse
import collections
import glob
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT = HERE.parent / "netlists" / "sh7v55_motor_rig.yaml"


def _records(folder):
    out = []
    for f in glob.glob(str(Path(folder) / "checkpoint-*.jsonl")):
        for line in open(f):
            try:
                out.append(json.loads(line))
            except ValueError:          # the line torn by the kill
                pass
    return out


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # a zombie is not alive
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except OSError:
        return True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("netlist", nargs="?", default=str(DEFAULT))
    ap.add_argument("--after", type=float, default=None, help="seconds before the kill")
    ap.add_argument("--kill-at", type=int, default=None, help="points done before the kill")
    ap.add_argument("--points", type=int, choices=(36, 144), default=36)
    args = ap.parse_args(argv)
    import numpy as np
    import pandas as pd
    x = "1" if args.points == 36 else "0.25,0.5,0.75,1"
    grid = f"n=250,500,750,1000,1500,2000;dp=25,50,100,150,200,225;x={x}"
    cmd = [sys.executable, "-c", "import sys; from hydrospice.cli.main import main; "
           "sys.exit(main(sys.argv[1:]))", "map", args.netlist, "--grid", grid, "--workers",
           "2", "--no-plots", "--quiet"]
    with tempfile.TemporaryDirectory() as tmp:
        a, b = Path(tmp) / "ref", Path(tmp) / "killed"
        t0 = time.perf_counter()
        subprocess.run(cmd + ["--out", str(a)], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        wall_ref = time.perf_counter() - t0
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd + ["--out", str(b)], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
        if args.after is not None:
            time.sleep(args.after)
        else:
            k = args.kill_at or args.points // 3
            while len({r["key"] for r in _records(b)}) < k and p.poll() is None:
                time.sleep(0.05)
        p.send_signal(signal.SIGKILL)
        p.wait()
        wall_killed = time.perf_counter() - t0
        before = _records(b)
        pids = {r["pid"] for r in before if "pid" in r}
        time.sleep(5.0)
        orphans = sorted(pid for pid in pids if _alive(pid))
        t0 = time.perf_counter()
        subprocess.run(cmd + ["--out", str(b)], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        wall_resume = time.perf_counter() - t0
        after = _records(b)
        counts = collections.Counter(r["key"] for r in after)
        ta, tb = pd.read_csv(a / "map.csv"), pd.read_csv(b / "map.csv")
        cols = [c for c in ta.columns if not c.startswith(("wall", "start", "error"))]
        na, nb = ta[cols].select_dtypes("number"), tb[cols].select_dtypes("number")
        diff = float(np.nanmax(np.abs(na.to_numpy() - nb.to_numpy())))
        same_nan = bool((na.isna().to_numpy() == nb.isna().to_numpy()).all())
    out = {"netlist": Path(args.netlist).name, "points": args.points,
           "killed_after_s": round(wall_killed, 1), "done_before_kill": len({r["key"] for r in before}),
           "computed_after_resume": len(after) - len(before),
           "duplicates": sum(v - 1 for v in counts.values() if v > 1),
           "orphan_workers": orphans, "max_abs_diff": diff, "same_missing": same_nan,
           "wall_reference_s": round(wall_ref, 1), "wall_killed_s": round(wall_killed, 1),
           "wall_resume_s": round(wall_resume, 1),
           "load_average": [round(v, 2) for v in os.getloadavg()]}
    print(json.dumps(out))
    ok = out["duplicates"] == 0 and not orphans and diff == 0.0 and same_nan
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
