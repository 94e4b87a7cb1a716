"""Compare and diagnose on the FULL hydro-mechanical unit, as a motor and as a pump.

The rigs are the shipped ones (netlists/sh7v55_motor_rig.yaml and sh7v55_pump_rig.yaml, each
with its spec beside it): the same analysis.rig.Rig runs them for map, compare, diagnose and
calibrate. Synthetic 'measurements' come from the rig WITH a hidden effect, plus 0.2 % noise
on the flows and the torque (as a bench measures them); the diagnosis gets the rig WITHOUT
the effect and must rank the hidden one
first and make the error fall to the noise level. Motor: a shaft seal (a torque loss that
falls relatively with pressure); pump: Coulomb friction proportional to the pressure load (a
constant eta_hm error). The flow candidate is pruned when eta_v is at the noise level. The integrator settings are the spec's
except a coarser output grid and no JIT (every candidate is another model structure: a C
build each would cost more than it saves on 6 points). The re-fit of base parameters with
every candidate (``free``) is tested on the cheaper fluid rig (tests/test_diagnose.py).
"""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrospice.analysis.compare import (compare, open_rig, read_measurements,
                                         synthetic_measurements, write_measurements)
from hydrospice.analysis.diagnose import diagnose
from hydrospice.cli.main import main

NET = Path(__file__).resolve().parents[1] / "netlists"
DATA = Path(__file__).resolve().parent / "data"
NOISE = 0.002
PERIODIC = {"n_per_period": 120, "rtol": 1e-7, "atol": 1e-7, "jit": False, "tol": 1e-5}


def grid(mode):
    return pd.DataFrame([dict(mode=mode, n_rpm=n, dp=dp * 1e5, V_frac=1.0)
                         for n in (500, 1500) for dp in (50, 150, 250)])


def check_found(d, key):
    ranked = [r.cand.key for r in d.results if r.status == "ok"]
    assert ranked and ranked[0] == key, d.text()
    assert d.best.explains, d.text()
    assert d.baseline.rms(d.channels) > 2 * NOISE, d.text()
    assert d.best.rms_all < 1.5 * NOISE, d.text()


def test_compare_runs_on_the_motor_and_the_pump_rig(tmp_path, capsys):
    """``hydrospice compare`` on the full unit's rigs with the shipped synthetic data sets:
    the errors are those of data made at other parameter values, a few tenths of a percent,
    not of a wrong operating point (which would be tens of percent)."""
    for rig, data in (("sh7v55_motor_rig.yaml", "measurements_sh7v55_synthetic.csv"),
                      ("sh7v55_pump_rig.yaml", "measurements_sh7v55_pump_synthetic.csv")):
        out = tmp_path / rig
        rc = main(["compare", str(NET / rig), str(DATA / data), "--out", str(out), "--quiet",
                   "--periodic", "jit=false", "--periodic", "n_per_period=120"])
        assert rc == 0, capsys.readouterr().err
        import json
        js = json.loads((out / "report.json").read_text())
        s = js["comparisons"][0]["summary"]
        assert s["eta_v"]["RMS [%]"] < 1.0 and s["eta_hm"]["RMS [%]"] < 3.0, s


@pytest.mark.parametrize("mode", ["motor", "pump"])
def test_hidden_effect_in_the_full_unit_is_found(mode, tmp_path):
    rig_file = NET / f"sh7v55_{mode}_rig.yaml"
    pts = grid(mode)
    if mode == "motor":
        key = "shaft_seal"
        hidden = {"type": "effects.ShaftSealFriction", "T0": 1.5, "c_w": 0.004,
                  "connect": {"flange": "unit.shaft"}}
    else:
        key = "coulomb_pressure"
        g = open_rig(rig_file, periodic=PERIODIC).unit_geometry()
        hidden = {"type": "effects.PressureLoadFriction", "c": 0.012,
                  **{k: g[k] for k in ("n_p", "D_pi", "R_A")}, "beta": g["beta_max"],
                  "connect": {"flange": "unit.shaft", "A": "unit.A", "B": "unit.B"}}
    truth = open_rig(rig_file, extra={"hidden": hidden}, periodic=PERIODIC)
    meas = synthetic_measurements(truth, pts, noise=NOISE, seed=3)
    d = diagnose(rig_file, meas, noise=NOISE, periodic=PERIODIC, refine=2,
                 candidates=["shaft_seal", "piston_churning", "coulomb_pressure",
                             "elastic_gap"])
    check_found(d, key)
    # the user adds the suggested line to the rig (a copy: its spec is then derived from the
    # circuit) and compares with the data as the bench wrote them: the error is the noise
    csv = write_measurements(meas, tmp_path / "bench.csv")
    text = rig_file.read_text().replace("netlist: sh7v55_unit.yaml",
                                        "netlist: 'hydrospice:sh7v55_unit.yaml'")
    text = text.replace("\ncomponents:\n", f"\ncomponents:\n  {d.best.line}\n", 1)
    mine = tmp_path / "rig_with_effect.yaml"
    mine.write_text(text)
    c = compare(open_rig(mine, periodic=PERIODIC), read_measurements(csv))
    rms = float(np.sqrt(np.nanmean(np.concatenate([c.errors[ch].to_numpy()
                                                   for ch in d.channels]) ** 2)))
    assert rms < 1.5 * NOISE, (d.best.line, c.summary())
