"""Calibration (issue 7) on the fluid calibration rig (netlists/calibration_fluid_rig.yaml):
synthetic measurements made by the model itself with known gap heights and frictions and
0.2 % noise; the GA recovers them within what the noise allows; the friction-only fast path
equals full re-simulation; runs are reproducible and resume after kill -9 to the same result.

Small populations; one process pool (2 workers) is shared by the tests of this module.
"""
import json
import math
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from hydrospice.calibration import ProblemError, load_problem
from hydrospice.calibration.levels import run_problem

ROOT = Path(__file__).resolve().parent.parent
NET = ROOT / "netlists"
MAP = NET / "calibration_fluid_rig_map.yaml"
TRUTH = {"unit.pgap.h_PC": 22e-6, "unit.gap_A.h_CV": 20e-6, "unit.gap_B.h_CV": 20e-6,
         "fric.T_c": 2.2, "fric.d": 0.006}
CAL = [(250, 200, 1.0), (500, 200, 0.25), (1000, 150, 0.5)]
VAL = [(1500, 150, 1.0), (750, 100, 0.5)]
NOISE = 2e-3


@pytest.fixture(scope="module")
def pool():
    """A persistent 2-worker process pool shared by the module's calibrations (the workers
    build each rig once)."""
    import concurrent.futures as cf
    import multiprocessing as mp
    ex = cf.ProcessPoolExecutor(2, mp_context=mp.get_context("spawn"))

    @contextmanager
    def factory(workers, scheduler, initializer, initargs):
        yield ex, 2

    yield factory
    ex.shutdown(wait=True, cancel_futures=True)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    from hydrospice.calibration.synthetic import write_synthetic
    d = tmp_path_factory.mktemp("calib")
    pts = [p + ("calibration",) for p in CAL] + [p + ("validation",) for p in VAL]
    path, rows = write_synthetic(d / "measurements_synthetic.csv", MAP, TRUTH, pts,
                                 noise=NOISE, seed=11, rtol=1e-7, tol=1e-6, workers=1)
    return d, path, rows


def write_problem(d: Path, name, params, *, objective="{level: second, mode: auto}",
                  optimizer="{population: 12, generations: 10, seed: 1}", fixed=None,
                  points="{calibration: csv, validation: csv}", jit=True, data="data.csv",
                  settle=1):
    fixed = fixed or {"unit.bjgap.h_SJ": "10 um"}
    lines = [f"name: {name}",
             "rig:",
             f"  map: {MAP}",
             f"  periodic: {{n_per_period: 144, settle_periods: {settle}, rtol: 1.0e-6, "
             f"atol: 1.0e-6, "
             f"jit: {'true' if jit else 'false'}}}",
             f"measurements: {data}",
             f"points: {points}",
             "parameters:"]
    lines += [f"  {k}: {v}" for k, v in params.items()]
    lines.append("fixed:")
    lines += [f"  {k}: {v}" for k, v in fixed.items()]
    lines += [f"objective: {objective}", f"optimizer: {optimizer}"]
    p = d / f"{name}.yaml"
    p.write_text("\n".join(lines) + "\n")
    return p


GAPS = {"h_PC": "{targets: unit.pgap.h_PC, bounds: [12 um, 32 um]}",
        "h_CV": "{targets: [unit.gap_A.h_CV, unit.gap_B.h_CV], bounds: [10 um, 30 um]}"}
FRICTION = {"T_c": "{targets: fric.T_c, bounds: [0 N*m, 5 N*m]}",
            "d": "{targets: fric.d, bounds: [0 N*m*s/rad, 0.02 N*m*s/rad]}"}


# ====================================================================== structure
def test_structure_friction_is_output_only_gaps_are_state():
    from hydrospice.calibration.problem import RigSpec
    from hydrospice.calibration.rig import CalRig
    from hydrospice.analysis.maps import load_map_spec
    rig = CalRig(RigSpec(load_map_spec(MAP).payload()))
    st = rig.structure()
    kinds = st.describe(["unit.pgap.h_PC", "unit.gap_A.h_CV", "unit.bjgap.h_SJ", "fric.T_c",
                         "fric.d", "dyno.w0"])
    assert kinds == {"unit.pgap.h_PC": "state", "unit.gap_A.h_CV": "state",
                     "unit.bjgap.h_SJ": "state", "fric.T_c": "output-only",
                     "fric.d": "output-only", "dyno.w0": "state"}
    ev, ehm, _ = rig.eta_deps()
    i = rig.model.param_index
    assert not ev[i("fric.T_c")] and ehm[i("fric.T_c")]        # friction: eta_hm only
    assert ev[i("unit.pgap.h_PC")] and ehm[i("unit.pgap.h_PC")]
    assert not rig.cache_mask()[i("fric.d")]


def test_fast_path_equals_full_resimulation(data):
    """Candidates that differ only in friction: objective values from the stored trajectory
    equal those of full re-simulations (to 1e-9; in fact bit for bit)."""
    from hydrospice.analysis.maps import InlineExecutor
    from hydrospice.calibration.evaluate import Evaluator
    from hydrospice.calibration.optimize import Job, objectives
    d, csv, _ = data
    prob = load_problem(write_problem(d, "fast", {**GAPS, **FRICTION}, jit=False,
                                      data=csv.name))
    from hydrospice.calibration.levels import check_parameters
    from hydrospice.calibration.rig import CalRig, register_rig
    rig = CalRig(prob.rig)
    register_rig(rig)
    check_parameters(prob, rig)
    ms, cal, val, _ = prob.load_points(rig.mode)
    ops = [rig.operating(i, p) for i, p in enumerate(cal[:2])]
    ex = InlineExecutor()
    fast = Evaluator(rig, prob.parameters, ops, ex)
    full = Evaluator(rig, prob.parameters, ops, ex, fast_path=False, cache=False)
    theta0 = np.array([22e-6, 19e-6, 2.5, 0.01])
    fast.references(theta0)
    full.refs = fast.refs
    job = Job("j", [0, 1], [2, 3], theta0, np.array([0.0, 0.0]), np.array([5.0, 0.02]),
              ["eta_hm"])
    X = np.random.default_rng(0).random((6, 2))
    F_fast, _ = objectives(fast, job, X, cal)
    F_full, _ = objectives(full, job, X, cal)
    assert np.max(np.abs(F_fast - F_full)) <= 1e-9
    assert fast.stats.simulated == 2 and fast.stats.fast == 10      # one trajectory a point
    assert full.stats.simulated == 12
    # a gap change is NOT served from the stored trajectory
    job2 = Job("g", [0, 1], [0], theta0, np.array([12e-6]), np.array([32e-6]), ["eta_v"])
    objectives(fast, job2, np.array([[0.3]]), cal)
    assert fast.stats.simulated == 4


# ====================================================================== second level
@pytest.fixture(scope="module")
def second(pool, data):
    d, csv, _ = data
    # settle_periods 0: each evaluation is the first period from the reference state (half
    # the cost; cycle means within 1.5e-4 of the periodic ones on this rig, < 0.1 sigma here);
    # the confirmation runs every point to periodic convergence
    prob = load_problem(write_problem(
        d, "second", {**GAPS, **FRICTION}, data=csv.name, settle=0,
        optimizer="{population: 16, generations: 15, seed: 1, refine: nelder-mead, "
                  "refine_maxfev: 40}"))
    return run_problem(prob, out=d / "out_second", progress=False, executor_factory=pool)


def test_second_level_recovers_gaps_and_friction_within_the_noise(second):
    r = second
    assert r.mode == "decomposed"
    # gaps against eta_v, frictions against eta_hm, then (the gaps also act on eta_hm: the
    # structure says so) a joint least-squares refinement of all four
    assert [s["free"] for s in r.stages] == [["h_PC", "h_CV"], ["T_c", "d"],
                                             ["h_PC", "h_CV", "T_c", "d"]]
    assert r.stages[2]["refine_only"] and r.stages[2]["jobs"][0]["refined"]["method"] == \
        "nelder-mead"                                   # the problem's refine: method
    ident = r.summary["identifiability"][0]
    for si, (stage, names) in enumerate(zip(r.stages, (["h_PC", "h_CV"], ["T_c", "d"]))):
        sigma = NOISE * np.asarray(ident[si]["std_per_unit_noise"])   # spread the noise allows
        ga = np.asarray(stage["jobs"][0]["ga"]["theta"])
        for a, n in enumerate(names):
            i = [p.name for p in r.parameters].index(n)
            true = TRUTH[r.parameters[i].targets[0]]
            # the GA's own result, and the refined one (reported separately)
            assert abs(ga[i] - true) <= 3 * sigma[a], (n, ga[i], true, sigma[a])
            assert abs(r.theta()[i] - true) <= 3 * sigma[a], (n, r.theta()[i], true)
    # the efficiencies are recovered to the noise level (confirmed by full simulations)
    cal = [p for p in r.summary["points"] if p["set"] == "calibration"]
    for e in ("eta_v", "eta_hm"):
        rms = math.sqrt(np.mean([(p[f"err_{e}_pct"] / 100) ** 2 for p in cal]))
        assert rms <= 2 * NOISE, (e, rms)
    val = [p for p in r.summary["points"] if p["set"] == "validation"]
    assert len(val) == 2 and all(p[f"err_{e}_pct"] < 1.0 for p in val for e in ("eta_v",
                                                                                  "eta_hm"))
    assert all(p["converged"] for p in r.summary["points"])
    # the friction stage ran on stored trajectories: no integration at all
    assert r.stages[1]["simulations"] == 0 and r.stats["fast"] > 0
    # spread is reported for every parameter
    for n, v in r.summary["parameters"].items():
        assert "population_std" in v and "std" in v and v["kind"] in ("state", "output-only")
    assert r.summary["parameters"]["T_c"]["kind"] == "output-only"


def test_second_level_outputs_and_overlay_apply(second):
    from hydrospice.solver.netlist import load_netlist
    out = second.out
    for f in ("calibrated.yaml", "errors.csv", "error_tables.md", "summary.json",
              "convergence.png", "checkpoint.pkl", "checkpoint.json"):
        assert (out / f).exists(), f
    assert list(out.glob("error_map_eta_v_V*.png"))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["level"] == "second" and summary["confirmed"]["validation"]
    c = load_netlist(NET / "calibration_fluid_rig.yaml", overlays=[out / "calibrated.yaml"])
    from hydrospice.solver import build
    m = build(c)
    th = second.values()
    assert m.param_values[m.param_index("unit.pgap.h_PC")] == pytest.approx(th["h_PC"], rel=1e-7)
    assert m.param_values[m.param_index("unit.gap_B.h_CV")] == pytest.approx(th["h_CV"], rel=1e-7)
    assert m.param_values[m.param_index("fric.d")] == pytest.approx(th["d"], rel=1e-7)
    assert "| speed [rpm] \\ dp [bar] |" in (out / "error_tables.md").read_text()


# ====================================================================== reproducibility
SMALL = dict(objective="{level: second, mode: eta_v}",
             optimizer="{population: 6, generations: 4, seed: 3}",
             points="{calibration: {n: [500], dp: [200]}, validation: none}", jit=False,
             settle=0)


def _same(a, b):
    assert [s["jobs"][0]["ga"] for s in a.stages] == [s["jobs"][0]["ga"] for s in b.stages]
    assert [s["jobs"][0]["history"] for s in a.stages] == \
        [s["jobs"][0]["history"] for s in b.stages]
    assert a.tracks == b.tracks


@pytest.fixture(scope="module")
def small(data):
    d, csv, _ = data
    prob = write_problem(d, "small", GAPS, data=csv.name, **SMALL)
    ref = run_problem(load_problem(prob), out=d / "out_small_a", workers=1, progress=False)
    return prob, ref


def test_same_seed_same_result_on_any_executor(small, pool, data):
    prob, a = small
    d = data[0]
    b = run_problem(load_problem(prob), out=d / "out_small_b", progress=False,
                    executor_factory=pool)
    _same(a, b)
    c = run_problem(load_problem(prob, overrides={"optimizer": {"seed": 4, "generations": 1}}),
                    out=d / "out_small_c", progress=False, executor_factory=pool)
    assert c.stages[0]["jobs"][0]["history"][0] != a.stages[0]["jobs"][0]["history"][0]


def test_dask_cluster_gives_the_same_result(small):
    """--scheduler: the workers of a Dask LocalCluster receive the main process's model
    (client.run) and give the in-process run's history to the last bit."""
    distributed = pytest.importorskip("distributed", reason="dask[distributed] not installed")
    prob, a = small
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        b = run_problem(load_problem(prob), out=prob.parent / "out_small_dask",
                        scheduler=cluster.scheduler_address, progress=False)
        # every Dask worker got the rig from the payload, none built the netlist
        with distributed.Client(cluster.scheduler_address) as client:
            kinds = client.run(_rig_kinds)
    assert b.stats["executor"] == "dask" and b.stats["workers"] == 2
    assert b.stats["simulated"] > 0
    _same(a, b)
    assert set(kinds.values()) == {("WorkerRig",)}


def _rig_kinds():
    from hydrospice.calibration import rig
    return tuple(sorted({type(r).__name__ for k, r in rig._RIGS.items()
                         if not k.startswith("spec-")}))


def test_resume_after_kill_gives_the_uninterrupted_result(small, data):
    prob, a = small
    out = data[0] / "out_small_killed"
    cmd = [sys.executable, "-m", "hydrospice.cli.main", "calibrate", str(prob), "--out",
           str(out), "--workers", "1", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    side = out / "checkpoint.json"
    t0 = time.time()
    gen = 0
    try:
        while time.time() - t0 < 120 and proc.poll() is None:
            try:
                j = json.loads(side.read_text())
                gen = max((x["generation"] for x in j["jobs"]), default=0)
            except (OSError, ValueError, KeyError):
                gen = 0
            if gen >= 2:
                os.kill(proc.pid, signal.SIGKILL)
                break
            time.sleep(0.02)
    finally:
        rc = proc.wait(timeout=60)
    assert rc == -signal.SIGKILL, "the run ended before it could be interrupted"
    assert 2 <= gen < 4
    b = run_problem(load_problem(prob), out=out, resume=True, workers=1, progress=False)
    _same(a, b)


def test_pareto_mode_runs_nsga2_and_reports_the_front(data):
    d, csv, _ = data
    prob = load_problem(write_problem(
        d, "pareto", FRICTION, data=csv.name, jit=False, settle=0,
        objective="{level: second, mode: pareto}",
        optimizer="{population: 8, generations: 3, seed: 5}",
        points="{calibration: {n: [500, 1000]}, validation: none}"))
    assert prob.algorithm == "nsga2"
    r = run_problem(prob, out=d / "out_pareto", workers=1, progress=False)
    (st,) = r.stages
    assert st["pareto"] and st["jobs"][0]["front"]
    F = np.array([f["F"] for f in st["jobs"][0]["front"]])
    assert F.shape[1] == 2
    best = st["jobs"][0]["ga"]["F"]               # the front member with the least sum
    assert best == pytest.approx(F.sum(axis=1).min())
    assert r.stats["simulated"] <= 2 + 2          # one trajectory per point (+ confirmation)


# ====================================================================== first level
def test_first_level_per_point_sets_and_lookup_table(pool, data):
    from hydrospice.calibration.lookup import LookupTable
    from hydrospice.solver.netlist import load_netlist
    d, csv, _ = data
    prob = load_problem(write_problem(
        d, "first", {"h_PC": GAPS["h_PC"], "T_c": FRICTION["T_c"]}, data=csv.name,
        fixed={"unit.bjgap.h_SJ": "10 um", "unit.gap_A.h_CV": "20 um",
               "unit.gap_B.h_CV": "20 um", "fric.d": "0.006 N*m*s/rad"},
        objective="{level: first, mode: decomposed}", settle=0,
        optimizer="{population: 6, generations: 4, seed: 2}",
        points="{calibration: {n: [250, 1000]}, validation: {n: [750]}}"))
    r = run_problem(prob, out=d / "out_first", progress=False, executor_factory=pool)
    assert len(r.tracks) == 2 and len(r.stages) == 3       # h_PC, T_c, joint refinement
    assert all(len(s["jobs"]) == 2 for s in r.stages)
    pts = {p["point"]: p for p in r.summary["points"]}
    truth = {row["point"]: row for row in data[2]}
    for p in pts.values():
        if p["set"] == "calibration":                 # per-point fit: to the noise level
            assert p["err_eta_v_pct"] < 0.5 and p["err_eta_hm_pct"] < 0.5
            # ... and the fitted model is as close to the noise-free truth as the noise
            for e in ("eta_v", "eta_hm"):
                true = truth[p["point"]][f"{e}_true"]
                assert abs(p[f"{e}_sim"] - true) / true <= 3 * NOISE, (p["point"], e)
        else:                                         # interpolated parameters
            assert p["err_eta_v_pct"] < 1.0 and p["err_eta_hm_pct"] < 1.0
    # per point: the parameters with their spread (final population, linearised per unit
    # of noise: one residual per parameter, so no residual-based std)
    for tr in r.tracks:
        block = r.summary["parameters"][tr["name"]]
        for name in ("h_PC", "T_c"):
            assert block[name]["population_std"] >= 0 and "identifiable" in block[name]
    for stages in r.summary["identifiability"]:
        assert all(len(st["std_per_unit_noise"]) == len(st["parameters"]) for st in stages)
    lt = LookupTable.load(r.out / "lookup.csv")
    assert lt.names == ["h_PC", "T_c"] and len(lt.points) == 2
    for tr in r.tracks:
        k = tr["points"][0]
        pt = r.points[k]
        v = lt(abs(pt.n_rpm), pt.dp / 1e5, pt.V_frac)
        assert v["h_PC"] == pytest.approx(tr["theta"][0], rel=1e-9)
    ov = r.out / "ov.yaml"
    lt.write_overlay(ov, 900, 170, 0.8)
    m = load_netlist(NET / "calibration_fluid_rig.yaml", overlays=[ov])
    assert m.components["unit.pgap"].instance.values["h_PC"] > 0
    assert list((r.out / "overlays").glob("*.yaml"))


def test_lookup_table_interpolates_a_grid_exactly(tmp_path):
    from hydrospice.calibration.lookup import LookupTable
    X = np.array([[n, dp, x] for n in (500, 1000, 2000) for dp in (100, 200) for x in (0.5, 1)],
                 float)
    f = lambda n, dp, x: 1e-5 + 1e-9 * n + 2e-8 * dp + 3e-6 * x     # noqa: E731
    Y = np.array([[f(*row)] for row in X])
    lt = LookupTable(["h"], ["um"], {"h": ["unit.pgap.h_PC"]}, {"h": "m"},
                     [f"p{i}" for i in range(len(X))], X, Y)
    lt = LookupTable.load(lt.save(tmp_path / "t.csv"))
    assert lt(1500, 150, 0.75)["h"] == pytest.approx(f(1500, 150, 0.75), rel=1e-9)
    assert lt(3000, 150, 0.75)["h"] == pytest.approx(f(2000, 150, 0.75), rel=1e-9)  # clamped
    assert lt.overlay(1500, 150, 0.75)["unit.pgap.h_PC"].endswith(" um")


# ====================================================================== problem errors
def test_problem_errors_name_file_line_and_the_closest_name(data, tmp_path):
    d, csv, _ = data
    p = write_problem(tmp_path, "bad", {"h_PC": "{targets: unit.pgap.hPC, bounds: seed}"},
                      data=str(csv))
    prob = load_problem(p)
    with pytest.raises(ProblemError) as ei:
        run_problem(prob, out=tmp_path / "o", workers=1, progress=False)
    msg = str(ei.value)
    assert msg.startswith(f"{p}:8:") and "parameters.h_PC.targets" in msg
    assert "did you mean unit.pgap.h_PC" in msg
    p2 = write_problem(tmp_path, "bad2", {"h_PC": "{targets: unit.pgap.h_PC, bounds: [5 bar, "
                                                  "9 bar]}"}, data=str(csv))
    with pytest.raises(ProblemError, match=r"bad2.yaml:8:.*parameters.h_PC.bounds: '5 bar' has "
                                           r"dimension"):
        run_problem(load_problem(p2), out=tmp_path / "o", workers=1, progress=False)
    (tmp_path / "bad3.yaml").write_text(p.read_text().replace("optimizer:", "optimiser:"))
    with pytest.raises(ProblemError, match=r"bad3.yaml:\d+:1: optimiser: unknown key; did you "
                                           r"mean optimizer"):
        load_problem(tmp_path / "bad3.yaml")


def test_resume_refuses_a_checkpoint_of_another_problem(small, data):
    prob, a = small
    other = load_problem(prob, overrides={"optimizer": {"population": 8}})
    with pytest.raises(ProblemError, match="belongs to another problem"):
        run_problem(other, out=data[0] / "out_small_a", resume=True, workers=1,
                    progress=False)


def test_cli_error_is_one_line_exit_2(tmp_path, capsys):
    from hydrospice.cli.main import main
    p = tmp_path / "p.yaml"
    p.write_text("rig: {map: nowhere.yaml}\nmeasurements: m.csv\nparameters: {a: x}\n")
    assert main(["calibrate", str(p)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {p}:1:") and "file not found" in err
    assert len(err.splitlines()) == 1


@pytest.mark.parametrize("name", ["calibration_fluid_second_level.yaml",
                                  "calibration_fluid_first_level.yaml",
                                  "calibration_sh7v55_second_level.yaml"])
def test_shipped_example_problems_load(name):
    prob = load_problem(NET / name)
    assert prob.parameters and Path(prob.measurements).exists()
    ms, cal, val, notes = prob.load_points("motor")
    assert cal and not ms.rejected
