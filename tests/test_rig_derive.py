"""A rig without a spec: derived from the built circuit (analysis.rigderive), for every shipped
unit - the fluid part, the full unit with the variable and with the fixed plate, the SH11C-like
unit - in motor and pump points; and the derivation agrees with the specs written by hand."""
from pathlib import Path

import pytest

from hydrospice.analysis.rig import Rig
from hydrospice.analysis.rigspec import MapError, MapSpec, Point, load_map_spec

NET = Path(__file__).resolve().parents[1] / "netlists"
COARSE = {"n_per_period": 90, "rtol": 1e-6, "atol": 1e-6, "tol": 1e-4, "jit": False,
          "settle": 0.0}


def derived(netlist) -> Rig:
    return Rig(MapSpec(str(Path(netlist).resolve()), None, str(netlist)), periodic=COARSE)


@pytest.mark.parametrize("rig", ["b1_bent_axis_fluid", "sh7v55_motor_rig", "sh7v55_pump_rig"])
def test_derivation_finds_what_the_hand_written_spec_names(rig):
    mine = derived(NET / f"{rig}.yaml")
    hand = Rig(load_map_spec(NET / f"{rig}.yaml"), model=mine.model)
    assert mine.spec.derived and mine.speed == hand.speed
    # a motor spec (B high) and the pump spec (A high) name the same two sources, swapped
    same = {mine.p_high[0], mine.p_low[0]} == {hand.p_high[0], hand.p_low[0]}
    assert same, (mine.p_high, mine.p_low, hand.p_high, hand.p_low)
    flows = {k: v[0] for k, v in mine.outputs.items() if k.startswith("Q_")}
    assert set(flows.values()) == {v[0] for k, v in hand.outputs.items() if k.startswith("Q_")}
    assert mine.unit == "unit" and mine.n_p == hand.n_p


def _variant(tmp_path, unit_file, extra_line=""):
    text = (NET / "sh7v55_motor_rig.yaml").read_text()
    text = text.replace("netlist: sh7v55_unit.yaml", f"netlist: 'hydrospice:{unit_file}'")
    f = tmp_path / f"rig_{unit_file}"
    f.write_text(text + extra_line)
    return f


@pytest.mark.parametrize("unit_file", ["sh7v55_unit.yaml", "sh7v55_unit_fixed.yaml",
                                       "sh11c_unit.yaml"])
def test_derived_rig_runs_every_unit_as_motor_and_pump(unit_file, tmp_path):
    rig = derived(_variant(tmp_path, unit_file))
    for mode in ("motor", "pump"):
        rec = rig.solve(Point(1000, 150, 1.0, mode=mode))
        assert rec["converged"], rec["error"]
        v = rec["si"]
        assert 0.85 < v["eta_v"] < 1.0 and 0.85 < v["eta_hm"] < 1.0, (mode, v)
        # at periodic state the unit stores no mass: high = low + drain (motor), low =
        # high + drain (pump), in volume flows of the same density
        bal = v["Q_high"] - v["Q_low"] - v["Q_drain"] if mode == "motor" else \
            v["Q_low"] - v["Q_high"] - v["Q_drain"]
        assert abs(bal) < 1e-4 * abs(v["Q_high"]), (mode, bal)


def test_a_circuit_that_is_not_a_rig_is_told_what_is_missing():
    with pytest.raises(MapError, match="no speed source"):
        derived(NET / "fullunit_pump_relief_load.yaml")
