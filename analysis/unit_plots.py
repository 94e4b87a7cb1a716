"""Standard plots of a bent-axis unit on a rig, against the shaft angle over the last
revolution: the layout of the seed's Fig. 13 (torque at the shaft and its ripple, a chamber
pressure, the bearings' equivalent dynamic loads, the piston balancing factors).

    hydrospice run                                   # writes out/sh7v55_motor_rig/
    python -m hydrospice.analysis.unit_plots out/sh7v55_motor_rig [--out fig13.png]
                                             [--unit unit] [--dyno dyno] [--piston 0]

or from Python: ``fig13(res, "fig13.png")`` with a ``solver.results.Result`` (or
``load_result(dir_or_file)`` for a saved run). Only result names are used (no library
import): ``{dyno}.flange.phi``/``.w``/``.tau`` (the speed source at the shaft), and
``{unit}.chambers.p``, ``{unit}.shaft.P_1``/``P_2``, ``{unit}.pistons.k_stat``/``k_dyn``.
The torque is the one the unit delivers to the dynamometer (``{dyno}.flange.tau``: > 0 in
motor mode, < 0 as a pump).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from hydrospice.solver.results import Result


def load_result(path):
    """A saved run (results.parquet or results.csv, or the folder holding them) as a
    ``Result`` (column headers ``name [unit]``)."""
    path = Path(path)
    if path.is_dir():
        cand = [path / "results.parquet", path / "results.csv"]
        path = next((c for c in cand if c.exists()), cand[0])
    df = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    cols = list(df.columns)
    t = df[cols[0]].to_numpy(float)
    names, units = [], []
    for c in cols[1:]:
        name, _, unit = c.rpartition(" [")
        names.append(name)
        units.append(unit[:-1] if unit.endswith("]") else "")
    return Result(t, names, units, df[cols[1:]].to_numpy(float).T, name=path.parent.name)


def last_revolution(res, dyno="dyno"):
    """Index mask and shaft angle (deg, 0..360) of the last whole revolution
    [2 pi k, 2 pi (k + 1)] of the shaft angle covered by the result."""
    phi = np.asarray(res[f"{dyno}.flange.phi"], float)
    turns = math.floor(phi[-1] / (2 * math.pi)) - 1 if phi[-1] >= phi[0] else \
        math.ceil(phi[-1] / (2 * math.pi))
    a = 2 * math.pi * turns
    lo, hi = (a, a + 2 * math.pi) if phi[-1] >= phi[0] else (a - 2 * math.pi, a)
    mask = (phi >= lo - 1e-9) & (phi <= hi + 1e-9)
    if mask.sum() < 3:                   # less than a revolution: take what there is
        mask = np.ones_like(phi, bool)
        lo = phi[0]
    return mask, np.degrees(phi[mask] - lo)


def _mean(y, x):
    return float(np.trapezoid(y, x) / (x[-1] - x[0])) if len(x) > 1 else float(y[0])


def fig13(res, path, unit="unit", dyno="dyno", piston=0, title=None):
    """Write the four-panel figure (PNG) to ``path``; returns the path and a dict of the
    plotted means (torque, ripple, bearing loads)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mask, x = last_revolution(res, dyno)
    get = lambda n: np.asarray(res[n], float)[..., mask]     # noqa: E731
    M = get(f"{dyno}.flange.tau")
    w = get(f"{dyno}.flange.w")
    p = get(f"{unit}.chambers.p")
    p_i = p[piston] if p.ndim == 2 else p
    P1, P2 = get(f"{unit}.shaft.P_1"), get(f"{unit}.shaft.P_2")
    ks, kd = get(f"{unit}.pistons.k_stat"), get(f"{unit}.pistons.k_dyn")
    ks, kd = (k[piston] if k.ndim == 2 else k for k in (ks, kd))
    n_rpm = _mean(w, x) * 30 / math.pi
    M_mean = _mean(M, x)
    info = {"n_rpm": n_rpm, "M_mean_Nm": M_mean, "M_ripple_Nm": float(M.max() - M.min()),
            "P_1_mean_N": _mean(P1, x), "P_2_mean_N": _mean(P2, x)}

    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    a = ax[0, 0]
    a.plot(x, M, lw=1.4, color="C0", label="torque at the shaft")
    a.axhline(M_mean, color="k", lw=0.8, ls="--", label=f"mean {M_mean:.1f} N m")
    rip = info["M_ripple_Nm"]
    a.set_title(f"shaft torque: ripple {rip:.1f} N m peak-to-peak "
                f"({100 * rip / abs(M_mean):.1f} % of the mean)" if M_mean else "shaft torque",
                fontsize=10)
    a.set_ylabel("torque [N m]")
    a.legend(fontsize=8, loc="lower right")
    a = ax[0, 1]
    a.plot(x, p_i / 1e5, lw=1.4, color="C3")
    a.set_title(f"pressure in chamber {piston}", fontsize=10)
    a.set_ylabel("pressure [bar]")
    a = ax[1, 0]
    a.plot(x, P1 / 1e3, lw=1.4, label=f"bearing C1 (mean {info['P_1_mean_N'] / 1e3:.1f} kN)")
    a.plot(x, P2 / 1e3, lw=1.4, label=f"bearing C2 (mean {info['P_2_mean_N'] / 1e3:.1f} kN)")
    a.set_title("equivalent dynamic bearing loads", fontsize=10)
    a.set_ylabel("load [kN]")
    a.legend(fontsize=8)
    a = ax[1, 1]
    a.plot(x, ks, lw=1.4, label="static")
    a.plot(x, kd, lw=1.4, label="dynamic")
    a.axhline(1.0, color="k", lw=0.6, ls=":")
    a.set_title(f"balancing factors of piston {piston} (> 1: lifts off the shaft)",
                fontsize=10)
    a.set_ylabel("balancing factor [-]")
    a.legend(fontsize=8)
    for a in ax.ravel():
        a.grid(alpha=0.3)
        a.set_xlim(0, 360)
        a.set_xticks(range(0, 361, 45))
    for a in ax[1]:
        a.set_xlabel("shaft angle over the last revolution [deg]")
    fig.suptitle(title or f"{res.name}: n = {n_rpm:.0f} rpm, last revolution", fontsize=11)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path, info


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="output folder of `hydrospice run` (or its results file)")
    ap.add_argument("--out", help="PNG to write (default: RUN/fig13.png)")
    ap.add_argument("--unit", default="unit", help="name of the unit instance")
    ap.add_argument("--dyno", default="dyno", help="name of the speed source at the shaft")
    ap.add_argument("--piston", type=int, default=0)
    args = ap.parse_args(argv)
    run = Path(args.run)
    res = load_result(run)
    out = Path(args.out) if args.out else (run if run.is_dir() else run.parent) / "fig13.png"
    path, info = fig13(res, out, unit=args.unit, dyno=args.dyno, piston=args.piston)
    print(f"wrote {path}: mean torque {info['M_mean_Nm']:.2f} N m, ripple "
          f"{info['M_ripple_Nm']:.2f} N m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
