"""Compare and diagnose on data with a hidden effect (issue 8).

Synthetic 'measurements' come from the rig tests/data/hidden_rig.yaml WITH a hidden effect
(random parameters inside its physical range, seeded: HYDROSPICE_TEST_SEED=... to draw
others) and with a slightly different piston gap than the model's (25 um in the model, 26 um
in the 'unit'), plus 0.2 % noise on the flows and the torque. The diagnosis gets only the data
and the rig WITHOUT the effect; it must rank the hidden effect first, and adding it (its one
netlist line) must make the error fall to the noise level. The hidden effects act on eta_hm
(shaft seal friction, Coulomb friction ~ pressure load) and on eta_v (pressure-dependent gap,
incomplete filling); a non-physical distortion must give "none of the candidates explains
it"; a user's own effect component in a file outside the project must make the error fall.
"""
import json
import os
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import hydrospice.library  # noqa: F401
from hydrospice.analysis.compare import (compare, open_rig, measurements_from_frame,
                                         read_measurements, synthetic_measurements,
                                         write_measurements)
from hydrospice.analysis.diagnose import diagnose, recalibrate, residual_structure
from hydrospice.analysis.effects_catalog import catalog, leakage_conductance

DATA = Path(__file__).resolve().parent / "data"
RIG = DATA / "hidden_rig.yaml"
SPEC = DATA / "hidden_rig_map.yaml"      # the rig spec, also for edited copies of RIG
NOISE = 0.002
SEED = int(os.environ.get("HYDROSPICE_TEST_SEED", "8"))
NPP = 12            # output points per period (means are exact integrals; small is enough)
FREE = ["unit.pgap.h_PC"]


def grid(mode="motor", speeds=(500, 1500, 2500), dps=(50, 200, 350)):
    return pd.DataFrame([dict(mode=mode, n_rpm=n, dp=dp * 1e5) for n in speeds for dp in dps])


def hidden_effect(key, rng, points):
    """(netlist component mapping, its true parameters) of a hidden effect, random values."""
    if key == "shaft_seal":
        p = {"T0": rng.uniform(0.4, 1.0), "c_w": rng.uniform(2e-3, 5e-3)}
        return {"type": "effects.ShaftSealFriction", **p,
                "connect": {"flange": "unit.shaft"}}, p
    if key == "coulomb_pressure":
        p = {"c": rng.uniform(0.006, 0.015)}
        return {"type": "effects.PressureLoadFriction", **p,
                "connect": {"flange": "unit.shaft", "A": "unit.A", "B": "unit.B"}}, p
    if key == "elastic_gap":
        rigid = open_rig(RIG, overrides={"unit.pgap.h_PC": "26 um"}, n_per_period=NPP)
        pts = measurements_from_frame(points).data
        K = leakage_conductance(rigid, (pts, rigid.evaluate(pts), None))
        p = {"k": rng.uniform(4e-9, 8e-9)}
        return {"type": "effects.ElasticGapLeakage", "K_ref": K, **p,
                "connect": {"A": "unit.A", "B": "unit.B", "case": "unit.case"}}, p
    if key == "incomplete_filling":
        p = {"A_s": rng.uniform(32e-6, 48e-6)}          # n_crit between 1500 and 2250 rpm
        return {"type": "effects.IncompleteFilling", **p,
                "connect": {"A": "unit.A", "B": "unit.B", "flange": "unit.shaft"}}, p
    raise KeyError(key)


def make_data(key, points, seed=SEED, distortion=None):
    rng = np.random.default_rng(seed)
    extra, truth = (None, {}) if key is None else hidden_effect(key, rng, points)
    rig = open_rig(RIG, extra={"hidden": extra} if extra else None,
                   overrides={"unit.pgap.h_PC": "26 um"}, n_per_period=NPP)
    dist = distortion(rng) if distortion else None
    return synthetic_measurements(rig, points, noise=NOISE, seed=seed, extra_error=dist), truth


def add_line(tmp_path, line, name="with_effect.yaml"):
    """The rig with one more line under components: (a user editing the netlist)."""
    text = RIG.read_text().replace("\ncomponents:\n", f"\ncomponents:\n  {line}\n", 1)
    f = tmp_path / name
    f.write_text(text)
    return f


def check_found(d, key, tmp_path):
    """The hidden effect is ranked first, explains the residual, and its line makes the error
    fall to the noise level."""
    ranked = [r.cand.key for r in d.results if r.status == "ok"]
    assert ranked[0] == key, d.text()
    best = d.best
    assert best.explains, d.text()
    before = d.baseline.rms(d.channels)
    assert before > 2 * NOISE, d.text()
    assert best.rms_all < 1.5 * NOISE, d.text()
    assert best.cosine > 0.5
    assert "Most likely missing" in d.verdict
    # add it: the suggested netlist line (fitted values) and the re-fitted base parameter
    f = add_line(tmp_path, best.line)
    sets = {k: f"{v!r}" for k, v in best.base_values.items()}
    rig = open_rig(f, spec=SPEC, overrides=sets, n_per_period=NPP)
    c = compare(rig, d.meas)
    rms = float(np.sqrt(np.nanmean(np.concatenate([c.errors[ch].to_numpy()
                                                   for ch in d.channels]) ** 2)))
    assert rms < 1.5 * NOISE, (best.line, c.summary())
    return rms


# ----------------------------------------------------------------------------- fast unit tests
def test_measurement_file_validation(tmp_path):
    """The project's measurement format (docs/measurements.md, calibration/measurements.py):
    bad rows reported with their line and excluded; raw flows give the efficiencies; the
    written synthetic data read back unchanged."""
    f = tmp_path / "m.csv"
    f.write_text(textwrap.dedent("""\
        # V_g_max: 61 cm^3
        point,mode,n [rpm],p_A [bar],p_B [bar],Q_A [L/min],Q_B [L/min],Q_dr [L/min],M [N*m]
        a,motor,1000,20,220,59.0,60.5,0.9,190
        b,motor,1500,20,220,89.5,91.0,0.9,189
        c,motor,1500,20,220,89.5,91.0,0.9,189
        d,motor,2000,20,,118,120,0.9,188
        e,pump,2500,220,20,150,149,0.9,abc
        """))
    m = read_measurements(f)
    assert len(m) == 2 and m.rejected == 3
    assert m.data["dp"].iat[0] == pytest.approx(200e5)
    assert m.data["p_LP"].iat[0] == pytest.approx(20e5)
    assert m.data["Q_HP"].iat[0] == pytest.approx(60.5 / 6e4)          # B is the high port
    V_g = 61e-6
    assert m.data["eta_v"].iat[0] == pytest.approx(V_g * 1000 / 60 / (60.5 / 6e4), rel=1e-9)
    assert m.data["eta_hm"].iat[0] == pytest.approx(190 / (V_g * 200e5 / (2 * np.pi)))
    msgs = "\n".join(m.excluded)
    assert "duplicate" in msgs and "p_B" in msgs and "abc" in msgs and "m.csv:7" in msgs
    # synthetic data written in the same format read back as they were
    pts = measurements_from_frame(grid(speeds=(1000,), dps=(100, 300))).data
    synth = pts.assign(Q_HP=[6e-4, 6.2e-4], Q_LP=[5.9e-4, 6e-4], Q_dr=[1e-5, 2e-5],
                       M=[90.0, 280.0], eta_v=[0.97, 0.95], eta_hm=[0.96, 0.97])
    back = read_measurements(write_measurements(synth, tmp_path / "s.csv", "note"))
    for c in ("dp", "Q_HP", "Q_LP", "Q_dr", "M", "eta_v", "eta_hm", "w"):
        assert back.data[c].to_numpy() == pytest.approx(synth[c].to_numpy(), rel=1e-9), c


def test_residual_structure_words():
    pts = measurements_from_frame(grid()).data
    n, dp = pts["n_rpm"].to_numpy() / 2500, pts["dp"].to_numpy() / 350e5
    rel = pd.DataFrame({"eta_hm": 0.004 * n / dp, "eta_v": 0.003 * dp / n})
    s = {x.channel: x for x in residual_structure(pts, rel, ["eta_hm", "eta_v"],
                                                  {"eta_hm": 1e-4, "eta_v": 1e-4})}
    assert s["eta_hm"].terms == ["n/dp"] and s["eta_hm"].speed == "grows"
    assert s["eta_hm"].pressure == "falls"
    assert "torque loss proportional to speed, independent of pressure" in s["eta_hm"].words
    assert s["eta_v"].terms == ["dp/n"]
    assert "leakage proportional to pressure" in s["eta_v"].words


# ----------------------------------------------------------------------------- hidden effects
@pytest.mark.parametrize("key", ["shaft_seal", "coulomb_pressure"])
def test_hidden_torque_loss_is_found(key, tmp_path):
    """eta_hm effects; the seal case runs through the command line (CSV in, JSON out)."""
    meas, truth = make_data(key, grid())
    if key == "shaft_seal":
        from hydrospice.cli.main import main
        csv = write_measurements(meas, tmp_path / "hidden_seal.csv", "hidden: shaft seal")
        out = tmp_path / "diag"
        rc = main(["diagnose", str(RIG), str(csv), "--free", FREE[0], "--noise", "0.2%",
                   "--n-per-period", str(NPP), "--out", str(out), "--quiet"])
        assert rc == 0
        js = json.loads((out / "report.json").read_text())
        assert js["best"] == key
        top = js["candidates"][0]
        assert top["key"] == key and top["verdict"] == "explains the residual"
        assert top["rms_after"] < 1.5 * NOISE < top["rms_before"] / 2
        assert {"bic", "aic", "bic_gain", "signature_match", "parameters"} <= set(top)
        assert (out / "report.html").exists() and (out / "residuals_before_after.svg").exists()
        # the loss torque is found at every measured speed (the split T0 / c_w less well),
        # to 3 sigma of the torque noise at the lowest pressure
        fit = top["parameters"]
        M_th = 61.3e-6 * 50e5 / (2 * np.pi)
        for n in (500, 1500, 2500):
            w = n * np.pi / 30
            assert fit["shaft_seal.T0"] + fit["shaft_seal.c_w"] * w == pytest.approx(
                truth["T0"] + truth["c_w"] * w, abs=3 * NOISE * M_th)
        return
    d = diagnose(RIG, meas, free=FREE, noise=NOISE, n_per_period=NPP, refine=2)
    check_found(d, key, tmp_path)
    assert d.best.values["coulomb_pressure.c"] == pytest.approx(truth["c"], rel=0.25)
    eta_hm = next(s for s in d.structure if s.channel == "eta_hm")
    assert eta_hm.above_noise and eta_hm.speed == "independent"


@pytest.mark.parametrize("key", ["elastic_gap", "incomplete_filling"])
def test_hidden_flow_loss_is_found(key, tmp_path):
    """eta_v effects: a leakage that grows with pressure (motor), a filling limit (pump)."""
    mode = "pump" if key == "incomplete_filling" else "motor"
    meas, truth = make_data(key, grid(mode))
    d = diagnose(RIG, meas, free=FREE, noise=NOISE, n_per_period=NPP, refine=2)
    check_found(d, key, tmp_path)
    (p, v), = truth.items()
    assert d.best.values[f"{key}.{p}"] == pytest.approx(v, rel=0.3)
    d.write(tmp_path / "report")
    js = json.loads((tmp_path / "report" / "report.json").read_text())
    assert js["best"] == key and js["before"]["points"] and js["after"]["points"]


def test_effect_outside_the_catalog_is_not_explained(tmp_path):
    """A non-physical distortion of the torque: 'none of the candidates explains it', and
    the residual is still described in n and dp."""
    def distortion(rng):
        a, ph = rng.uniform(0.012, 0.02), rng.uniform(0, 2 * np.pi)

        def f(out, res):
            x, y = out["n_rpm"].to_numpy() / 2500, out["dp"].to_numpy() / 350e5
            out["M"] = out["M"] * (1 + a * np.sin(2 * np.pi * 1.5 * x + ph) * np.cos(3 * np.pi * y))
        return f
    meas, _ = make_data(None, grid(), distortion=distortion)
    d = diagnose(RIG, meas, free=FREE, noise=NOISE, n_per_period=NPP, refine=2)
    assert "None of the candidates explains the residual" in d.verdict, d.text()
    assert not any(r.explains for r in d.results)
    eta_hm = next(s for s in d.structure if s.channel == "eta_hm")
    assert eta_hm.above_noise and eta_hm.words in d.verdict
    assert any(w in eta_hm.words for w in ("speed", "pressure"))


def test_user_effect_from_own_file(tmp_path, monkeypatch, request):
    """A user-written effect component in a file outside the project: discovered without
    editing the project, added by one netlist line, re-calibrated, and the error falls
    (hydrospice compare, before / after)."""
    plugin = tmp_path / "my_windage.py"
    plugin.write_text(textwrap.dedent('''\
        """Windage of the shaft flange: T = k_w |w|^1.5 sign(w) (a law not in the catalog)."""
        import casadi as ca
        from hydrospice.components import Component, Param
        from hydrospice.ports import Rotary

        class Windage(Component, type_name="user.Windage"):
            """Windage loss T = k_w |w|^1.5 taken from the shaft."""
            candidate = {"key": "windage", "title": "flange windage (user)",
                         "acts_on": "eta_hm", "signature": "a torque loss ~ w^1.5",
                         "params": [{"name": "k_w", "lo": 0.0, "hi": 1e-3, "off": 0.0,
                                     "unit": "1"}],
                         "connect": {"flange": "{unit}.shaft"}}
            flange = Rotary()
            k_w = Param("1", 0.0, "windage coefficient, N m (s/rad)^1.5", min=0)

            def equations(self, m):
                w = self.flange.w
                T = self.k_w * ca.fabs(w) ** 1.5 * ca.tanh(w / 0.1)
                m.eq(self.flange.tau, T, "torque")
                m.output("tau", T, "N*m", "loss torque")
        '''))
    monkeypatch.setenv("HYDROSPICE_PLUGINS", str(plugin))
    assert "windage" in [c.key for c in catalog()]          # discovered, project untouched
    from hydrospice.components import REGISTRY
    request.addfinalizer(lambda: REGISTRY.pop("user.Windage", None))   # not in later catalogs
    # the unit 'has' windage: data from the rig with the user's component
    text = RIG.read_text().replace("\ncomponents:\n", "\nplugins: [my_windage.py]\ncomponents:\n"
                                   "  windage: {type: user.Windage, k_w: 2.0e-4, "
                                   "connect: {flange: unit.shaft}}\n", 1)
    truth_rig = tmp_path / "truth.yaml"
    truth_rig.write_text(text)
    meas = synthetic_measurements(open_rig(truth_rig, spec=SPEC, n_per_period=NPP), grid(), noise=NOISE,
                                  seed=SEED)
    csv = write_measurements(meas, tmp_path / "meas.csv")
    # the user's model: the rig plus the same one line, coefficient unknown (0)
    mine = tmp_path / "mine.yaml"
    mine.write_text(text.replace("k_w: 2.0e-4", "k_w: 0"))
    fr = recalibrate(open_rig(mine, spec=SPEC, n_per_period=NPP), read_measurements(csv),
                     ["windage.k_w=0:1e-3"], noise=NOISE)
    assert fr.values["windage.k_w"] == pytest.approx(2.0e-4, rel=0.1)
    assert fr.rms() < 1.5 * NOISE
    from hydrospice.cli.main import main
    out = tmp_path / "cmp"
    rc = main(["compare", str(mine), str(csv), "--fit", "windage.k_w=0:1e-3", "--before",
               str(RIG), "--spec", str(SPEC), "--n-per-period", str(NPP), "--out", str(out),
               "--quiet"])
    assert rc == 0
    js = json.loads((out / "report.json").read_text())
    before, after = js["comparisons"]
    assert before["label"] == "before" and after["label"] == "after"
    assert after["summary"]["eta_hm"]["RMS [%]"] < 0.3 < before["summary"]["eta_hm"]["RMS [%]"]
    assert (out / "error_maps.png").exists() and (out / "residuals.svg").exists()


if __name__ == "__main__":   # regenerate the example data sets of docs/diagnosis.md
    for key, mode in (("shaft_seal", "motor"), ("elastic_gap", "motor"),
                      ("incomplete_filling", "pump")):
        m, truth = make_data(key, grid(mode))
        f = write_measurements(m, DATA / f"hidden_{key}.csv",
                               f"synthetic measurements (tests/test_diagnose.py, seed {SEED}): "
                               f"tests/data/hidden_rig.yaml with unit.pgap.h_PC = 26 um and a "
                               f"hidden effect; 0.2 % noise on Q_HP, Q_LP, Q_dr and M.\n"
                               f"(the hidden effect is named in the file name; its values are "
                               f"{ {k: float(f'{v:.4g}') for k, v in truth.items()} })")
        print("wrote", f)
