"""One operating point, four commands, one answer (issue 13).

``map`` (analysis.maps), ``compare`` (analysis.evaluate through analysis.compare),
``calibrate`` (calibration.rig / calibration.evaluate) and synthetic data
(calibration.synthetic -> analysis.synthetic) all run the same ``analysis.rig.Rig``: the same
parameters of the point, the same periodic steady state, the same efficiencies. So at one
point of the full hydro-mechanical motor, and of the pump, they report the same eta_v, eta_hm
and flows to 1e-6 relative. What is left between them is the periodic convergence (tol 1e-8)
and the integration (rtol 1e-9): the calibration integrates with its own interval
integrator from its reference state.
"""
from pathlib import Path

import numpy as np
import pytest

from hydrospice.analysis.compare import open_rig, read_measurements
from hydrospice.analysis.maps import Grid, load_map_spec, run_map
from hydrospice.analysis.parallel import InlineExecutor
from hydrospice.calibration.evaluate import Evaluator
from hydrospice.calibration.measurements import load_measurements
from hydrospice.calibration.problem import RigSpec
from hydrospice.calibration.rig import CalRig
from hydrospice.calibration.synthetic import write_synthetic

NET = Path(__file__).resolve().parents[1] / "netlists"
TOL, RTOL, N = 1e-8, 1e-9, 180
PERIODIC = {"tol": TOL, "rtol": RTOL, "atol": RTOL, "n_per_period": N, "jit": False,
            "settle": 0.0, "min_periods": 3}
POINT = (1000.0, 150.0, 1.0)          # rpm, bar, displacement fraction


def _map(netlist):
    ms = load_map_spec(netlist)
    ms.map = {**ms.map, "periodic": {**(ms.map.get("periodic") or {}), **PERIODIC}}
    res = run_map(ms, Grid((POINT[0],), (POINT[1],), (POINT[2],)), workers=1, progress=False)
    rec = next(iter(res.records.values()))
    assert rec["converged"], rec["error"]
    si = rec["si"]
    return {"eta_v": si["eta_v"], "eta_hm": si["eta_hm"], "Q_high": abs(si["Q_high"]),
            "torque": abs(si["torque"])}


def _synthetic(netlist, path):
    _, rows = write_synthetic(path, netlist.with_name(netlist.stem + "_map.yaml"), {},
                              [POINT + ("both",)], noise=0.0, rtol=RTOL, tol=TOL)
    return {"eta_v": rows[0]["eta_v_true"], "eta_hm": rows[0]["eta_hm_true"]}


def _compare(netlist, csv):
    ev = open_rig(netlist, periodic=PERIODIC)
    f = ev.evaluate(read_measurements(csv).data)
    assert bool(f["converged"].iat[0])
    return {"eta_v": f["eta_v"].iat[0], "eta_hm": f["eta_hm"].iat[0],
            "Q_high": f["Q_HP"].iat[0], "torque": f["M"].iat[0]}


def _calibrate(netlist, csv):
    payload = load_map_spec(netlist).payload()
    rig = CalRig(RigSpec(payload, n_per_period=N, settle_periods=1, rtol=RTOL, atol=RTOL,
                         tol=TOL, reference_tol=TOL, max_periods=60, ode_alone="false"))
    ops = [rig.operating(0, load_measurements(csv).points[0])]
    E = Evaluator(rig, [], ops, InlineExecutor())
    E.references(np.zeros(0))
    r = E.evaluate([(np.zeros(0), 0)])[0]
    assert r["error"] is None, r["error"]
    return {"eta_v": r["eta_v"], "eta_hm": r["eta_hm"], "Q_high": abs(r["Q_high"]),
            "torque": abs(r["torque"])}


@pytest.mark.parametrize("rig", ["sh7v55_motor_rig", "sh7v55_pump_rig"])
def test_map_compare_calibrate_and_synthetic_agree_at_one_point(rig, tmp_path):
    netlist = NET / f"{rig}.yaml"
    csv = tmp_path / "point.csv"
    got = {"synthetic": _synthetic(netlist, csv), "map": _map(netlist),
           "compare": _compare(netlist, csv), "calibrate": _calibrate(netlist, csv)}
    ref = got["map"]
    assert 0.8 < ref["eta_v"] < 1.0 and 0.8 < ref["eta_hm"] < 1.0
    for who, vals in got.items():
        for k, v in vals.items():
            assert v == pytest.approx(ref[k], rel=1e-6), (who, k, v, ref[k])
