"""Calibration on index-1 DAE rigs and with measured temperatures (issue 7).

* The hydro-mechanical SH7V55 rig: its fluid ODE sees no algebraic unknown (the mechanics is
  an equilibrium the fluid states never see), so an evaluation integrates the ODE alone and
  solves the mechanics afterwards, only when eta_hm is wanted; checked against IDAS
  integrating the whole DAE, for gap (state), piston-friction (algebraic) and churning
  (output-only) parameters - no model number is written down here, only the two routes
  compared with each other.
* Measured temperatures set the fluid's viscosity (Walther / ASTM D341 through nu40 and
  nu100): the parameter vector against a hand computation, and the simulated efficiencies
  against a rig whose viscosity is fixed to that value.
"""
import math
from pathlib import Path

import numpy as np
import pytest

from hydrospice.calibration import ProblemError, load_problem

ROOT = Path(__file__).resolve().parent.parent
NET = ROOT / "netlists"


# ====================================================================== ODE alone (SH7V55)
@pytest.fixture(scope="module")
def sh7():
    from hydrospice.analysis.maps import load_map_spec
    from hydrospice.calibration.problem import RigSpec
    from hydrospice.calibration.rig import CalRig, register_rig
    payload = load_map_spec(NET / "sh7v55_motor_rig_map.yaml").payload()
    alone = CalRig(RigSpec(payload, n_per_period=72, settle_periods=0))
    if not alone.ode_alone:
        pytest.skip("the SH7V55 rig's ODE now depends on algebraic unknowns (model changed): "
                    "the ODE-alone route does not apply")
    idas = CalRig(RigSpec(payload, n_per_period=72, settle_periods=0, ode_alone="false"),
                  maprig=alone.map)
    register_rig(alone)
    register_rig(idas)
    return alone, idas


def test_ode_alone_then_mechanics_equals_the_whole_dae(sh7):
    from hydrospice.analysis.maps import InlineExecutor
    from hydrospice.calibration.evaluate import Evaluator
    from hydrospice.calibration.measurements import Point
    from hydrospice.calibration.problem import ParamSpec
    alone, idas = sh7
    assert not idas.ode_alone
    st = alone.structure()
    kinds = st.describe(["unit.pgap.h_PC", "unit.pistons.f_pi_cb", "unit.pistons.C_d"])
    assert kinds == {"unit.pgap.h_PC": "state", "unit.pistons.f_pi_cb": "algebraic",
                     "unit.pistons.C_d": "output-only"}
    params = [ParamSpec("h_PC", ["unit.pgap.h_PC"], 5e-6, 40e-6),
              ParamSpec("f_pi_cb", ["unit.pistons.f_pi_cb"], 0.001, 0.6),
              ParamSpec("C_d", ["unit.pistons.C_d"], 0.1, 2.0)]
    pt = Point("t", 1, "p1", "motor", 1500 * math.pi / 30, 150e5, 1.0, p_A=1e5, p_B=151e5,
               high_port="B")
    ex = InlineExecutor()
    Ea = Evaluator(alone, params, [alone.operating(0, pt)], ex)
    Ei = Evaluator(idas, params, [idas.operating(0, pt)], ex, fast_path=False, cache=False)
    theta0 = np.array([20e-6, 0.06, 1.0])
    Ea.references(theta0)
    assert Ea.refs[0].converged and Ea.refs[0].Z is not None and np.isfinite(Ea.refs[0].Z).all()
    Ei.refs = Ea.refs
    cands = [np.array([16e-6, 0.06, 1.0]), np.array([16e-6, 0.3, 1.0]),
             np.array([16e-6, 0.3, 1.8]), np.array([26e-6, 0.15, 0.5])]
    # eta_v alone: the ODE is integrated, the mechanics is not solved
    rv = Ea.evaluate([(cands[0], 0)], effs=["eta_v"])[0]
    (tr,) = [t for t in Ea.cache.values()]
    assert not tr.z_ok and tr.solver == "ode alone" and math.isnan(rv["eta_hm"])
    ra = Ea.evaluate([(c, 0) for c in cands])
    ri = Ei.evaluate([(c, 0) for c in cands])
    assert Ea.stats.simulated == 2            # one ODE integration per gap value
    assert Ei.stats.simulated == 4            # IDAS: every candidate
    for a, b in zip(ra, ri):
        # two integrators at rtol 1e-6: cycle means agree far below the 0.2 % noise level
        assert a["eta_v"] == pytest.approx(b["eta_v"], abs=2e-4)
        assert a["eta_hm"] == pytest.approx(b["eta_hm"], abs=2e-4)
    # the frictions act on eta_hm and not on eta_v (the structure, seen in the numbers)
    assert ra[0]["eta_v"] == ra[1]["eta_v"] == ra[2]["eta_v"]
    assert ra[1]["eta_hm"] < ra[0]["eta_hm"] and ra[2]["eta_hm"] < ra[1]["eta_hm"]
    assert ri[1]["eta_hm"] < ri[0]["eta_hm"] and ri[2]["eta_hm"] < ri[1]["eta_hm"]


# ====================================================================== temperatures
CSV = """# measurements with oil temperatures
point,mode,n [rpm],p_A [bar],p_B [bar],V_frac [%],eta_v [1],eta_hm [1],T_oil [degC],set
c40,motor,1000,1,201,100,0.95,0.95,40,calibration
c80,motor,1000,1,151,100,0.95,0.95,80,calibration
"""
CSV_NO_T = """point,mode,n [rpm],p_A [bar],p_B [bar],V_frac [%],eta_v [1],eta_hm [1]
c1,motor,1000,1,151,100,0.95,0.95
"""


def _problem(tmp_path, temperature, csv=CSV):
    (tmp_path / "m.csv").write_text(csv)
    text = (f"rig:\n  map: {NET / 'calibration_fluid_rig_map.yaml'}\n"
            "  periodic: {n_per_period: 72, settle_periods: 0, jit: false}\n"
            + (f"  temperature: {temperature}\n" if temperature else "")
            + "measurements: m.csv\n"
            "parameters:\n  h_PC: {targets: unit.pgap.h_PC, bounds: seed}\n")
    p = tmp_path / "temp.yaml"
    p.write_text(text)
    return p


def _walther_by_hand(nu40, nu100, T):
    """ASTM D341: log10(log10(nu_cSt + 0.7)) = A - B log10(T / K) through the two points."""
    y40 = math.log10(math.log10(nu40 * 1e6 + 0.7))
    y100 = math.log10(math.log10(nu100 * 1e6 + 0.7))
    B = (y40 - y100) / (math.log10(373.15) - math.log10(313.15))
    A = y40 + B * math.log10(313.15)
    return (10 ** (10 ** (A - B * math.log10(T))) - 0.7) * 1e-6


def test_measured_temperature_sets_the_viscosity(tmp_path):
    from hydrospice.analysis.maps import InlineExecutor
    from hydrospice.calibration.evaluate import Evaluator
    from hydrospice.calibration.problem import RigSpec
    from hydrospice.calibration.rig import CalRig, register_rig
    prob = load_problem(_problem(tmp_path, "{column: T_oil, viscosity: fluid.mu0, nu40: 46 cSt, "
                                           "nu100: 6.8 cSt, rho: 850 kg/m^3}"))
    assert prob.rig.temperature["nu40"] == pytest.approx(46e-6)
    rig = CalRig(prob.rig)
    register_rig(rig)
    ms, cal, val, _ = prob.load_points(rig.mode)
    ops = [rig.operating(i, p) for i, p in enumerate(cal + val)]
    i = rig.model.param_index("fluid.mu0")
    assert ops[0].p[i] == pytest.approx(46e-6 * 850, rel=1e-12)        # 40 C: nu40 itself
    assert ops[1].p[i] == pytest.approx(_walther_by_hand(46e-6, 6.8e-6, 353.15) * 850,
                                        rel=1e-12)
    default = float(rig.model.param_values[i])
    # the simulated efficiencies are those of the rig with that viscosity fixed
    mu80 = float(ops[1].p[i])
    fixed = CalRig(RigSpec(prob.rig.map_payload, n_per_period=72, settle_periods=0,
                           fixed={"fluid.mu0": mu80}), maprig=rig.map)
    register_rig(fixed)
    from hydrospice.calibration.problem import ParamSpec
    par = [ParamSpec("h_PC", ["unit.pgap.h_PC"], 5e-6, 40e-6)]
    th = np.array([22e-6])
    res = []
    for r, pt in ((rig, cal[1]), (fixed, cal[1]), (rig, cal[0])):
        E = Evaluator(r, par, [r.operating(0, pt)], InlineExecutor())
        E.references(th)
        res.append(E.evaluate([(th, 0)])[0])
    assert res[0]["eta_v"] == pytest.approx(res[1]["eta_v"], rel=1e-12)
    assert res[0]["eta_hm"] == pytest.approx(res[1]["eta_hm"], rel=1e-12)
    # hotter oil leaks more: a lower volumetric efficiency at the same point
    assert res[0]["eta_v"] < res[2]["eta_v"]
    # without a temperature block the constant-viscosity fluid keeps its value
    rig2 = CalRig(load_problem(_problem(tmp_path, None)).rig, maprig=rig.map)
    assert rig2.operating(0, cal[1]).p[i] == default
    # a file without the temperature column: the netlist's value, noted
    p3 = load_problem(_problem(tmp_path / "..", "{viscosity: fluid.mu0, nu40: 46 cSt, "
                                                "nu100: 6.8 cSt}", CSV_NO_T))
    rig3 = CalRig(p3.rig, maprig=rig.map)
    op3 = rig3.operating(0, p3.load_points(rig3.mode)[1][0])
    assert op3.p[i] == default and "no T_oil" in op3.notes[0]


@pytest.mark.parametrize("spec, msg", [
    ("{viscosity: fluid.mu0, nu40: 46 cSt}", r"temperature: viscosity: needs nu100"),
    ("{column: T_X, param: fluid.T}", r"temperature.column: expected one of T_oil"),
    ("{param: fluid.T, nu40: 46 cSt}", r"temperature.nu40: only with viscosity"),
    ("{viscosity: fluid.mu0, nu40: 46 bar, nu100: 7 cSt}", r"temperature.nu40: '46 bar'"),
    ("{column: T_oil}", r"temperature: give param: .* or viscosity:"),
])
def test_temperature_block_errors_name_file_and_line(tmp_path, spec, msg):
    p = _problem(tmp_path, spec)
    with pytest.raises(ProblemError, match=msg) as ei:
        load_problem(p)
    assert str(ei.value).startswith(f"{p}:")


def test_temperature_of_an_unknown_parameter_names_the_line(tmp_path):
    from hydrospice.calibration.levels import run_problem
    p = _problem(tmp_path, "{viscosity: fluid.mu, nu40: 46 cSt, nu100: 6.8 cSt}")
    with pytest.raises(ProblemError, match=r"temp.yaml:4:.*rig.temperature.*fluid.mu0") as ei:
        run_problem(load_problem(p), out=tmp_path / "o", workers=1, progress=False)
    assert len(str(ei.value).splitlines()) == 1
