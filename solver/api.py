"""The solver's front door: ``build`` a circuit once, ``simulate`` it many times.

    model = build(circuit)                       # flatten, analyse, assemble (symbolic)
    res = simulate(model, t_end=0.3, n_out=1001) # compile the integrator, run, name results
    res["vol.p"]                                  # Pa, on res.t

Parameters stay symbolic: ``simulate(model, params={"orf.A": 2e-6})`` reuses the build.
"""
from __future__ import annotations

import time as _time

import numpy as np

from .assemble import Model, build_model
from .circuit import SIMULATION_DEFAULTS, Circuit
from .events import run_with_events
from .init import initialise
from .integrate import Integrator, check_values
from .results import Result
from .structure import analyse
from .system import flatten


def build(circuit: Circuit) -> Model:
    t0 = _time.perf_counter()
    flat = flatten(circuit)
    t1 = _time.perf_counter()
    eqs = flat.equations
    st = analyse(flat.table, [e.expr for e in eqs], [e.name for e in eqs],
                 [e.component for e in eqs], [e.kind for e in eqs])
    t2 = _time.perf_counter()
    model = build_model(flat, st)
    model.build_times.update(flatten_s=t1 - t0, structure_s=t2 - t1,
                             total_s=_time.perf_counter() - t0)
    return model


def grid_for(settings) -> np.ndarray:
    return np.linspace(float(settings["t_start"]), float(settings["t_end"]),
                       int(settings["n_out"]))


def simulate(model_or_circuit, params: dict | None = None, grid=None, **settings) -> Result:
    model = model_or_circuit if isinstance(model_or_circuit, Model) else build(model_or_circuit)
    s = dict(SIMULATION_DEFAULTS)
    s.update(model.flat.circuit.simulation)
    s.update(settings)
    grid = grid_for(s) if grid is None else np.asarray(grid, float)
    p = model.params(params)
    if model.events:
        return _simulate_events(model, grid, s, p)
    integ = Integrator(model, grid, s)
    # initialisation always runs: it checks the fixed start values
    init = initialise(model, p, s.get("init", "fixed"), float(grid[0]))
    X, Z, Q, V, wall, stats = integ.run(p, x0=init.xs0 * model.x_nom,
                                        z0=init.zs0 * model.z_nom if len(model.z) else None)
    names = model.value_names + model.quad_names
    units = model.value_units + model.quad_units
    data = np.vstack([V, Q]) if Q.size else V
    stats = dict(stats)
    stats["solver"] = integ.solver
    stats["compile_s"] = integ.build_s
    stats["init"] = init.report()
    return Result(grid, names, units, data, wall, stats, model.flat.circuit.name)


def _simulate_events(model, grid, s, p) -> Result:
    init = initialise(model, p, s.get("init", "fixed"), float(grid[0]))
    X, Z, Q, Pk, log, wall = run_with_events(model, grid, s, p, init.xs0, init.zs0)
    V = np.array(model.values_fn.map(len(grid))(grid, X, Z, Pk))
    check_values(model, grid, V)
    names = model.value_names + model.quad_names
    units = model.value_units + model.quad_units
    data = np.vstack([V, Q]) if Q.size else V
    stats = {"solver": "step-and-check events", "events": log, "init": init.report()}
    return Result(grid, names, units, data, wall, stats, model.flat.circuit.name)
