"""Run a model with a progress bar, save results (CSV, Parquet) and plots (PNG).

The integration is split into segments along the output grid so the bar can move; each
segment restarts BDF from the last state (exactly the state at the segment boundary: an
output time), which costs a few extra steps and changes nothing else.
"""
from __future__ import annotations

import json
import time as _time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .api import grid_for, simulate
from .circuit import SIMULATION_DEFAULTS
from .init import initialise
from .integrate import check_values
from .interval import AlgebraicNewton, IntervalIntegrator
from .results import Result


def simulate_segments(model, settings=None, params=None, segments=20, progress=True) -> Result:
    """Simulate with a progress bar: the output grid is cut into equal segments, all served
    by ONE compiled interval integrator (``solver.interval.IntervalIntegrator``), so a JIT
    build compiles once. Initial values are checked and made consistent as in ``simulate``."""
    s = dict(SIMULATION_DEFAULTS)
    s.update(model.flat.circuit.simulation)
    s.update(settings or {})
    grid = grid_for(s)
    p = model.params(params)
    if model.events or len(model.x) == 0:
        return simulate(model, params=params, **{k: v for k, v in s.items()})
    n_int = len(grid) - 1
    # the largest number of equal segments not above `segments`
    nseg = max(k for k in range(1, min(segments, n_int) + 1) if n_int % k == 0)
    per = n_int // nseg
    init = initialise(model, p, s.get("init", "fixed"), float(grid[0]))
    integ = IntervalIntegrator(model, s, np.linspace(0, 1, per + 1)[1:])
    bar = None
    if progress:
        bar = tqdm(total=float(grid[-1] - grid[0]), unit="s", desc=model.flat.circuit.name,
                   bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s simulated [{elapsed}<{remaining}]")
    xs, zs = init.xs0, init.zs0
    Xs, Zs, Qs = [xs[:, None]], [zs[:, None]], [np.zeros((model.quad.numel(), 1))]
    q_off = np.zeros(model.quad.numel())
    wall, steps = 0.0, 0
    t0 = _time.perf_counter()
    for k in range(nseg):
        a, b = grid[k * per], grid[(k + 1) * per]
        X, Z, Q = integ.run(a, b, xs, zs, p)
        steps += integ.steps()
        Xs.append(X)
        Zs.append(Z)
        Qs.append(Q + q_off[:, None])
        xs, zs = X[:, -1], (Z[:, -1] if Z.size else zs)
        q_off = q_off + (Q[:, -1] if Q.size else 0)
        if bar:
            bar.update(float(b - a))
    wall = _time.perf_counter() - t0
    if bar:
        bar.close()
    X, Z, Q = np.hstack(Xs), np.hstack(Zs), np.hstack(Qs)
    if len(model.z):
        # the algebraic values at the output times, polished by Newton as in simulate()
        Z = AlgebraicNewton(model).polish(grid, X, Z, p)   # X: scaled states
    V = np.array(model.values_fn.map(len(grid))(grid, X, Z, np.repeat(p[:, None], len(grid), 1)))
    check_values(model, grid, V)
    data = np.vstack([V, Q]) if Q.size else V
    return Result(grid, model.value_names + model.quad_names, model.value_units + model.quad_units,
                  data, wall, {"init": init.report(), "nsteps": steps},
                  model.flat.circuit.name)


#: SI unit -> (factor, engineering unit) for plots, as a hydraulics engineer reads them
DISPLAY_UNITS = {"Pa": (1e-5, "bar"), "m^3/s": (6e4, "L/min"), "rad/s": (30 / np.pi, "rpm"),
                 "m^3": (1e6, "cm^3"), "rad": (180 / np.pi, "deg"), "kg/s": (1.0, "kg/s")}


def plot_result(res: Result, names, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = [n for n in names if n in res] or [n for n in res.names if n.endswith(".p")][:6]
    if not names:
        return None
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 2.2 * len(names) + 0.5), sharex=True,
                             squeeze=False)
    for ax, n in zip(axes[:, 0], names):
        y = res[n]
        unit = res.unit(n)
        scale, label = DISPLAY_UNITS.get(unit, (1.0, unit))
        if y.ndim == 2:
            for i, row in enumerate(y):
                ax.plot(res.t, row * scale, lw=0.8, label=f"[{i}]")
        else:
            ax.plot(res.t, y * scale, lw=1.0)
        ax.set_ylabel(f"{n}\n[{label}]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(res.name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run_and_report(model, out: Path, plots=(), progress=True, settings=None):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = _time.perf_counter()
    res = simulate_segments(model, settings, progress=progress)
    csv = res.save(out / "results.csv")
    pq = res.save(out / "results.parquet")
    png = plot_result(res, list(plots), out / "plots.png")
    summary = {"netlist": model.flat.circuit.file, "build_s": model.build_times.get("total_s"),
               "wall_s": res.wall_s, "steps": res.stats.get("nsteps"),
               "states": len(model.x), "algebraic": len(model.z),
               "total_s": _time.perf_counter() - t0}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"{model.flat.circuit.name}: {len(model.x)} states, {len(model.z)} algebraic, "
          f"{res.stats.get('nsteps')} steps, {res.wall_s:.3f} s integration")
    print(f"wrote {csv}, {pq}" + (f", {png}" if png else ""))
    return res
