"""Operating maps: parallel = serial, resume without recomputation, start-independence,
unconverged points marked, units in the tidy table and the dataset, plots, CLI, Dask."""
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import hydrospice.library  # noqa: F401
from hydrospice.analysis import maps
from hydrospice.analysis.maps import Grid, MapError, Point, Rig, load_map_spec, run_map
from hydrospice.analysis.periodic import PeriodicRunner
from hydrospice.library.bentaxis import efficiency as eff
from hydrospice.solver import build
from hydrospice.solver.netlist import load_netlist

NET = Path(__file__).resolve().parent.parent / "netlists"
B1 = NET / "b1_bent_axis_fluid.yaml"
#: the C compilation (jit) costs more than it saves on a few points
NOJIT = {"simulation.jit": "false"}
GRID = Grid(speed=(500, 1000), dp=(100, 200), displacement=(0.5, 1.0))


@pytest.fixture(scope="module")
def rig():
    return Rig(load_map_spec(B1, overrides=NOJIT))


@pytest.fixture(scope="module")
def pool_map(rig):
    """The 8-point map on 2 worker processes."""
    return run_map(rig.spec, GRID, workers=2, progress=False, rig=rig)


def _serial_chain(points, outputs):
    """A chain of points with a PeriodicRunner of our own: built here from the netlist, the
    parameters written out by hand, each point from the last one's periodic state."""
    m = build(load_netlist(B1, overrides=NOJIT))
    # the map's settings: the non-quadrature outputs' means integrated by the solver, the
    # quadratures under error control
    runner = PeriodicRunner(m, n_per_period=360, settings={"rtol": 1e-8, "atol": 1e-8,
                                                            "jit": False, "quad_err_con": True},
                            quad_outputs=[o for o in outputs if o not in m.quad_names])
    xs, out = None, []
    for n, dp, x in points:
        p_high = 1e5 + dp * 1e5
        beta = math.asin(x * math.sin(math.radians(25)))
        p = m.params({"dyno.w0": n * math.pi / 30, "supply.p": p_high, "tank.p": 1e5,
                      "unit.chambers.beta": beta, "unit.vol_B.p0": p_high,
                      "unit.chambers.p0": p_high, "unit.vol_A.p0": 1e5})
        # absolute floors of the convergence test: 1 % of the theoretical mass flow, torque
        # and the pressure difference (B1: 7 pistons, D 20 mm, R_A 32.8 mm)
        V_g = 7 * math.pi / 4 * 0.02 ** 2 * 2 * 0.0328 * x * math.sin(math.radians(25))
        Q_th, M_th = V_g * n / 60, V_g * dp * 1e5 / (2 * math.pi)
        rho = p[m.param_index("fluid.rho0")]
        scales = {o: 0.01 * (rho * Q_th if o.endswith(".mass") else M_th if "M_kin" in o
                             else dp * 1e5 if o.endswith(".p") else Q_th) for o in outputs}
        r = runner.run(60.0 / n, outputs, p=p, xs0=xs, tol=1e-5, max_periods=60,
                       scales=scales)
        assert r.converged
        out.append((r, m, p))
        xs = r.xs_end
    return out


def test_parallel_map_equals_serial_periodic_runs(rig, pool_map):
    assert pool_map.stats["workers"] == 2 and pool_map.stats["computed"] == GRID.size
    assert not pool_map.failed
    pids = {r["pid"] for r in pool_map.records.values()}
    assert len(pids) == 2                                  # both workers took part
    worst = 0.0
    for x in GRID.displacement:
        for dp in GRID.dp:
            chain = [(n, dp, x) for n in GRID.speed]
            for (r, m, p), (n, _, _) in zip(_serial_chain(chain, rig.averaged), chain):
                rec = pool_map.record(Point(n, dp, x))
                assert rec["converged"] and rec["periods"] == r.periods
                for k, v in r.averages.items():
                    if v != 0:
                        worst = max(worst, abs(rec["raw"][k] - v) / abs(v))
                    else:
                        assert rec["raw"][k] == 0
                # the efficiencies of the map are efficiency.py's on these means
                rho = p[m.param_index("fluid.rho0")]
                Q_B = r.averages["unit.meter_B.mass"] / rho
                M = r.averages["unit.chambers.int_M_kin"]
                dp_ports = r.averages["unit.vol_B.p"] - r.averages["unit.vol_A.p"]
                w = n * math.pi / 30
                V_g = 7 * math.pi / 4 * 0.02 ** 2 * 2 * 0.0328 * x * math.sin(math.radians(25))
                e = eff.efficiencies("motor", Q_B, M, w, dp_ports, V_g)
                for k in ("eta_v", "eta_hm", "eta_t"):
                    assert rec["values"][k] == pytest.approx(e[k], rel=1e-9)
    assert worst < 1e-9


def test_interrupted_map_resumes_without_recomputing(rig, pool_map, tmp_path, monkeypatch):
    calls = []
    solve = Rig.solve

    def counting(self, point, start=None):
        calls.append(point.key)
        return solve(self, point, start)

    monkeypatch.setattr(Rig, "solve", counting)
    # "interrupted": only part of the grid was done
    part = Grid(speed=(500,), dp=(100, 200), displacement=(1.0,))
    a = run_map(rig.spec, part, tmp_path, workers=1, progress=False, rig=rig)
    assert a.stats["computed"] == 2 and len(calls) == 2
    cp = Path(a.stats["checkpoint"])
    assert len(cp.read_text().splitlines()) == 2           # appended point by point
    with open(cp, "a") as f:                               # a line torn by the interrupt
        f.write('{"spec_key": "' + rig.key + '", "key": "n=1000|dp=1')
    full = Grid(speed=(500, 1000), dp=(100, 200), displacement=(1.0,))
    calls.clear()
    b = run_map(rig.spec, full, tmp_path, workers=1, progress=False, rig=rig)
    assert b.stats["computed"] == 2 and b.stats["skipped"] == 2
    assert sorted(calls) == sorted(Point(1000, dp, 1.0).key for dp in (100, 200))
    # the resumed chains went on from the stored periodic states: the same numbers as the
    # uninterrupted map
    for pt in full.points():
        ref = pool_map.record(pt)
        got = b.record(pt)
        assert got["start"] == ref["start"]
        for k, v in ref["raw"].items():
            assert got["raw"][k] == pytest.approx(v, rel=1e-12, abs=1e-300)
    calls.clear()
    c = run_map(rig.spec, full, tmp_path, workers=2, progress=False, rig=rig)
    assert c.stats["computed"] == 0 and c.stats["skipped"] == 4 and not calls
    # a second map on the same checkpoint at the same time is refused
    held = maps.open_checkpoint(cp)
    try:
        with pytest.raises(MapError, match="another map is running"):
            run_map(rig.spec, full, tmp_path, workers=1, progress=False, rig=rig)
    finally:
        held.close()


def test_periodic_answer_does_not_depend_on_the_start(rig, pool_map):
    pt = Point(1000, 200, 1.0)
    ref = pool_map.record(pt)                 # warm-started from 500 rpm
    assert ref["start"] == Point(500, 200, 1.0).key
    m = rig.model
    x0 = np.array(m.x0(rig.params(pt))).ravel()
    other = pool_map.record(Point(500, 100, 0.5))["xs_end"]
    for start in (None, {"xs": 1.3 * x0}, {"xs": 0.6 * x0}, {"xs": other}):
        r = rig.solve(pt, start)
        assert r["converged"]
        for k, v in ref["raw"].items():
            assert r["raw"][k] == pytest.approx(v, rel=1e-5, abs=1e-12)
        for k in ("eta_v", "eta_hm", "eta_t", "torque_ripple", "flow_ripple"):
            assert r["values"][k] == pytest.approx(ref["values"][k], rel=1e-5)


def test_tidy_table_and_dataset_carry_units(pool_map, tmp_path):
    import pyarrow.parquet as pq
    import xarray as xr
    paths = pool_map.save(tmp_path)
    df = pd.read_csv(paths["csv"])
    assert len(df) == GRID.size
    assert all(c.endswith("]") and " [" in c for c in df.columns)
    for c in ("n [rpm]", "dp [bar]", "displacement [1]", "converged [-]", "periods [1]",
              "Q_high [L/min]", "Q_low [L/min]", "Q_drain [L/min]", "torque [N*m]",
              "eta_v [1]", "eta_hm [1]", "eta_t [1]", "torque_ripple [1]", "flow_ripple [1]",
              "Q_loss_pgap [L/min]", "Q_loss_gap_A [L/min]", "Q_loss_gap_B [L/min]",
              "Q_loss_bjgap [L/min]", "P_loss [kW]"):
        assert c in df.columns, c
    assert df["converged [-]"].all()
    # B1 at 100 %, 1000 rpm, 200 bar: the unit's 61 cm^3 and sensible efficiencies
    row = df[(df["n [rpm]"] == 1000) & (df["dp [bar]"] == 200) & (df["displacement [1]"] == 1)]
    assert row["V_g [cm^3]"].item() == pytest.approx(60.97, rel=1e-3)
    assert 0.9 < row["eta_t [1]"].item() < 1.0
    # drain = sum of the leakage paths (mass balance of the case), motor: Q_high = Q_low + Q_dr
    leaks = row[[c for c in df.columns if c.startswith("Q_loss_")]].sum(axis=1).item()
    assert leaks == pytest.approx(row["Q_drain [L/min]"].item(), rel=1e-4)
    assert row["Q_high [L/min]"].item() == pytest.approx(
        row["Q_low [L/min]"].item() + row["Q_drain [L/min]"].item(), rel=1e-5)
    units = json.loads(pq.read_schema(paths["parquet"]).metadata[b"units"])
    assert units["torque"] == "N*m" and units["n"] == "rpm"
    assert pd.read_parquet(paths["parquet"]).shape == df.shape
    ds = xr.load_dataset(paths["nc"], engine="scipy")
    assert dict(ds.sizes) == {"displacement": 2, "dp": 2, "n": 2, "angle": 361}
    for v in list(ds.data_vars) + list(ds.coords):
        assert ds[v].attrs.get("units"), v
    assert ds["eta_t"].sel(n=1000, dp=200, displacement=1.0).item() == \
        pytest.approx(row["eta_t [1]"].item(), rel=1e-12)


def test_unconverged_points_are_marked_and_never_warm_start(rig, tmp_path):
    spec = load_map_spec(B1, overrides=NOJIT)
    spec.map["periodic"] = dict(spec.map["periodic"], tol=1e-14, max_periods=3)
    r2 = Rig(spec, model=rig.model)
    g = Grid(speed=(1000, 2000), dp=(100,), displacement=(1.0,))
    res = run_map(spec, g, tmp_path, workers=1, progress=False, rig=r2)
    assert res.stats["failed"] == 2 and len(res.failed) == 2
    for pt in g.points():
        rec = res.record(pt)
        assert rec["converged"] is False and rec["periods"] == 3
        assert rec["start"] == "cold"                       # not from an unconverged state
    df = res.table()
    assert not df["converged [-]"].any() and (df["periods [1]"] == 3).all()
    assert df["eta_t [1]"].notna().all()                    # kept in the table, flagged
    ds = res.dataset()
    assert np.isnan(ds["eta_t"].values).all() and (ds["converged"].values == 0).all()
    # a rerun keeps them (same spec, same answer) unless asked to retry
    again = run_map(spec, g, tmp_path, workers=1, progress=False, rig=r2)
    assert again.stats["computed"] == 0
    retry = run_map(spec, g, tmp_path, workers=1, progress=False, rig=r2, retry_failed=True)
    assert retry.stats["computed"] == 2


def test_spec_and_grid_errors(rig):
    m = rig.model
    spec = load_map_spec(B1, overrides=NOJIT)
    bad = dict(spec.map, speed="dyno.w00")
    with pytest.raises(MapError, match="did you mean dyno.w0"):
        Rig(maps.MapSpec(spec.netlist, bad, spec.file), model=m)
    bad = dict(spec.map, outputs=dict(spec.map["outputs"], torque="unit.chambers.p"))
    with pytest.raises(MapError, match="vector"):
        Rig(maps.MapSpec(spec.netlist, bad, spec.file), model=m)
    bad = {k: v for k, v in spec.map.items() if k != "displacement"}
    r = Rig(maps.MapSpec(spec.netlist, bad, spec.file), model=m)
    assert r.default_grid.displacement == (1.0,) or "grid" in bad
    with pytest.raises(MapError, match="fixed displacement"):
        r.check_grid(Grid(displacement=(0.5, 1.0)))
    g = Grid.parse("n=250:1000:4;dp=25,100 bar,20MPa;x=50%,1", rig.default_grid)
    assert g.speed == (250, 500, 750, 1000) and g.dp == (25, 100, 200)
    assert g.displacement == (0.5, 1.0)
    assert Grid.parse("seed").size == 6 * 6 * 4
    assert Grid.parse(None, rig.default_grid) == Grid.seed()
    with pytest.raises(MapError):
        Grid.parse("rpm=0")
    # the rig's parameters at a point
    ov = rig.overrides(Point(1500, 150, 0.5))
    assert ov["dyno.w0"] == pytest.approx(1500 * math.pi / 30)
    assert ov["supply.p"] == pytest.approx(151e5) and ov["tank.p"] == pytest.approx(1e5)
    assert math.sin(ov["unit.chambers.beta"]) == pytest.approx(0.5 * math.sin(math.radians(25)))
    assert ov["unit.chambers.p0"] == ov["supply.p"]


def test_map_block_inside_the_rig_netlist(rig, tmp_path):
    """A map: block in the rig netlist itself is removed before the netlist is read (line
    numbers kept) and gives the same rig as the separate spec file."""
    import yaml
    spec_doc = yaml.safe_load((NET / "b1_rig_map.yaml").read_text())
    text = B1.read_text().replace("netlist: bentaxis_fluid_unit.yaml",
                                  f"netlist: {NET / 'bentaxis_fluid_unit.yaml'}")
    text = text.replace("\nconnections:", "\nmap:\n" + "\n".join(
        "  " + line for line in yaml.safe_dump(spec_doc["map"], sort_keys=False).splitlines()) +
        "\nconnections:")
    rig_file = tmp_path / "rig_with_map.yaml"
    rig_file.write_text(text)
    spec = load_map_spec(rig_file, overrides=NOJIT)
    assert spec.embedded
    r = Rig(spec)
    assert r.averaged == rig.averaged and r.units() == rig.units()
    assert np.array_equal(r.params(Point(750, 50, 0.75)), rig.params(Point(750, 50, 0.75)))
    assert maps.find_map_spec(B1) == NET / "b1_rig_map.yaml"
    assert maps.find_map_spec(NET / "pump_relief_load.yaml") is None


def test_cli_map_and_plots(tmp_path, capsys):
    from hydrospice.cli.main import main
    out = tmp_path / "m"
    rc = main(["map", str(B1), "--grid", "n=500,1000;dp=100,200;x=1", "--out", str(out),
               "--workers", "1", "--set", "simulation.jit=false", "--quiet"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "4 points (4 computed" in text
    for f in ("map.csv", "map.parquet", "map.nc", "efficiency_maps.png", "efficiency_maps.svg",
              "loss_breakdown.png", "loss_breakdown.svg", "ripple.png", "ripple.svg"):
        assert (out / f).stat().st_size > 1000, f
    rc = main(["map", str(B1), "--grid", "n=500,1000;dp=100,200;x=1", "--out", str(out),
               "--workers", "1", "--set", "simulation.jit=false", "--quiet", "--no-plots"])
    assert rc == 0 and "(0 computed, 4 from the checkpoint)" in capsys.readouterr().out
    assert main(["map", str(NET / "pump_relief_load.yaml")]) == 2      # no map spec
    assert "no map spec" in capsys.readouterr().err


def test_dask_cluster_gives_the_same_map(rig, pool_map):
    distributed = pytest.importorskip("distributed", reason="dask[distributed] not installed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        g = Grid(speed=(500, 1000), dp=(200,), displacement=(1.0,))
        res = run_map(rig.spec, g, scheduler=cluster.scheduler_address, progress=False,
                      rig=rig)
    assert res.stats["executor"] == "dask" and res.stats["computed"] == 2
    for pt in g.points():
        ref = pool_map.record(pt)
        got = res.record(pt)
        for k, v in ref["raw"].items():
            assert got["raw"][k] == pytest.approx(v, rel=1e-9, abs=1e-300)
