"""Time series over the shaft angle in compare: the file format and its validation, and the
error trace of a model against 'measurements' made from the same model with a known
perturbation (the error recovers the perturbation), in the report's HTML and JSON."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

import hydrospice.library  # noqa: F401
from hydrospice.analysis import series as S
from hydrospice.analysis.compare import (compare, open_rig, measurements_from_frame,
                                         write_compare_report)

DATA = Path(__file__).resolve().parent / "data"
RIG = DATA / "hidden_rig.yaml"


@pytest.fixture(scope="module")
def evaluated():
    """The diagnosis tests' rig (B1 fluid unit, cheap) at two motor points, evaluated by
    compare (periodic states in the rig's cache)."""
    import pandas as pd
    rig = open_rig(RIG, n_per_period=24)
    pts = pd.DataFrame({"point": ["a", "b"], "mode": ["motor", "motor"],
                        "n_rpm": [1000.0, 1500.0], "dp": [150e5, 100e5], "p_LP": [20e5, 20e5],
                        "V_frac": [1.0, 1.0], "M": [140.0, 90.0]})
    meas = measurements_from_frame(pts, source="points.csv")
    cmp = compare(rig, meas)
    return rig, meas, cmp


def _model_rows(rig, meas, angles, perturb):
    """'Measured' series: the model's own revolution at the given angles, plus a known
    perturbation per channel (SI)."""
    rows = []
    for i, pt in meas.data.iterrows():
        ang, mod = S.model_revolution(rig, i, pt, ["M", "p_B"])
        for a in angles:
            r = {"point": pt["point"], "angle": float(a)}
            for c in ("M", "p_B"):
                r[c] = float(S._periodic_interp(ang, mod[c], np.array([a]))[0]) + \
                    perturb[c](math.radians(a))
            rows.append(r)
    return rows


def test_error_over_the_shaft_angle_recovers_a_known_perturbation(evaluated, tmp_path):
    rig, meas, cmp = evaluated
    # the measurement's perturbation: a torque ripple of 3 N m at 3 / rev and a 0.4 bar
    # pressure offset; the samples fall between the model's output points (0.5 deg off)
    perturb = {"M": lambda a: 3.0 * math.sin(3 * a + 0.3), "p_B": lambda a: 0.4e5}
    angles = np.arange(0.5, 360.0, 2.0)
    f = tmp_path / "ripple.csv"
    S.write_series(f, _model_rows(rig, meas, angles, perturb), ["M", "p_B"],
                   metadata={"note": "model + known perturbation"})
    ss = S.read_series(f, meas)
    assert len(ss) == 4 and not ss.rejected
    sc = S.compare_series(rig, meas, ss)
    for r in sc.rows:
        s = sc.samples[(r["point"], r["channel"])]
        expect = -np.array([perturb[r["channel"]](math.radians(a)) for a in s["angle"]])
        amp = np.max(np.abs(expect))
        # the error trace (model - measured) is minus the perturbation, to the model's own
        # interpolation between its 1-degree output points
        assert np.max(np.abs(s["error"] - expect)) < 0.02 * amp, r
        if r["channel"] == "p_B":
            assert r["mean_offset"] == pytest.approx(-0.4, rel=0.02)       # bar
        else:
            assert r["rms_error"] == pytest.approx(3.0 / math.sqrt(2), rel=0.03)
    # the torque has the n_p-fold ripple of the 7 pistons: the model trace is not flat
    rM = [r for r in sc.rows if r["channel"] == "M"][0]
    assert rM["ripple_model"] > 0.01 * abs(np.mean(sc.samples[("a", "M")]["model"]))
    # in the report: overlays (PNG, SVG), the table, the JSON with every sample
    files = write_compare_report(cmp, tmp_path / "rep", series=sc)
    assert (tmp_path / "rep" / "series.png").stat().st_size > 1000
    assert (tmp_path / "rep" / "series.svg").stat().st_size > 1000
    html = Path(files["html"]).read_text()
    assert "over the shaft angle" in html and "data:image/png;base64" in html
    js = json.loads(Path(files["json"]).read_text())
    got = js["series"]["series"]
    assert len(got) == 4 and len(got[0]["error"]) == len(angles)
    # no perturbation: the error is the interpolation residual only
    f0 = tmp_path / "exact.csv"
    S.write_series(f0, _model_rows(rig, meas, angles, {"M": lambda a: 0.0,
                                                       "p_B": lambda a: 0.0}), ["M", "p_B"])
    sc0 = S.compare_series(rig, meas, S.read_series(f0, meas))
    for r in sc0.rows:
        assert r["lag [deg]"] == 0.0
        assert r["rms_rel_error [%]"] < 1e-6


def test_phase_lag_of_the_model(evaluated, tmp_path):
    """A measured trace that leads the model by 4 deg: the lag is found."""
    rig, meas, _ = evaluated
    pt = meas.data.iloc[0]
    ang, mod = S.model_revolution(rig, 0, pt, ["M"])
    a = np.arange(0.0, 360.0, 0.5)
    rows = [{"point": "a", "angle": float(x),
             "M": float(S._periodic_interp(ang, mod["M"], np.array([(x + 4.0) % 360]))[0])}
            for x in a]
    f = tmp_path / "lead.csv"
    S.write_series(f, rows, ["M"])
    sc = S.compare_series(rig, meas, S.read_series(f, meas))
    assert sc.rows[0]["lag [deg]"] == pytest.approx(4.0, abs=0.5)


def test_series_file_validation(tmp_path):
    import pandas as pd
    meas = measurements_from_frame(pd.DataFrame({"point": ["a"], "mode": ["motor"],
                                                 "n_rpm": [1000.0], "dp": [1e7]}),
                                   source="points.csv")

    def bad(text, match):
        f = tmp_path / "s.csv"
        f.write_text(text)
        with pytest.raises(S.SeriesError, match=match):
            S.read_series(f, meas)

    bad("point,angle [deg],M [bar]\na,0,1\n", r"s.csv:1: column 'M \[bar\]': unit 'bar' has "
        r"dimension .*expected N\*m")
    bad("point,angle [deg],torq [N*m]\n", r"column 'torq \[N\*m\]': unknown column; did you "
        "mean")
    bad("point,angle [flurb],M\n", r"unknown unit .flurb.")
    bad("point,M [N*m]\n", r"exactly one of 'angle \[deg\]' and 't \[s\]'")
    bad("angle [deg],M [N*m]\n", r"no 'point' column")
    bad("point,angle [deg],M,M\n", "given twice")
    # rows: one message each, the row or sample excluded, the rest used
    lines = ["# angle_offset: 10 deg", "point,angle [deg],M [N*m],p_B [bar]"]
    lines += [f"a,{k * 30},{100 + k},150" for k in range(12)]
    lines += ["a,400,,150", "zz,5,1,1", "a,fast,1,1", "a,7"]
    f = tmp_path / "ok.csv"
    f.write_text("\n".join(lines) + "\n")
    ss = S.read_series(f, meas)
    msgs = "\n".join(ss.rejected)
    assert "ok.csv:15: M: missing value; sample excluded" in msgs
    assert "ok.csv:16: point: unknown point 'zz' (points of points.csv: a)" in msgs
    assert "ok.csv:17: angle: not a number ('fast')" in msgs
    assert "ok.csv:18: the row has 2 fields, the header 4" in msgs
    byc = {s.channel: s for s in ss.series}
    assert len(byc["M"].angle) == 12 and len(byc["p_B"].angle) == 13
    assert byc["M"].angle[0] == pytest.approx(10.0)                  # the offset applied
    assert byc["p_B"].value[0] == pytest.approx(150e5)               # SI
    # too few samples, a duplicated angle: the series is excluded with its reason
    f.write_text("point,t [ms],M\n" + "".join(f"a,{k},1\n" for k in range(5)) + "a,0,2\n")
    with pytest.raises(S.SeriesError, match="no usable series.*given twice"):
        S.read_series(f, meas)
    f.write_text("point,t [ms],M\n" + "".join(f"a,{k},1\n" for k in range(5)))
    with pytest.raises(S.SeriesError, match="5 good samples, at least 8"):
        S.read_series(f, meas)
    # time -> angle with the point's speed: 1000 rpm = 6 deg per ms
    f.write_text("point,t [ms],M\n" + "".join(f"a,{k},1\n" for k in range(10)))
    s = S.read_series(f, meas).series[0]
    assert s.angle[1] == pytest.approx(6.0)


def test_cli_compare_with_series(evaluated, tmp_path, capsys):
    """hydrospice compare RIG MEAS.csv --series SERIES.csv: the series table on the console,
    the overlays in the report; a bad series file is one line and exit code 2."""
    from hydrospice.cli.main import main
    src = (DATA / "hidden_shaft_seal.csv").read_text().splitlines()
    head = [ln for ln in src if ln.startswith("#")] + [ln for ln in src if
                                                        ln.startswith("point,")]
    rows = [ln for ln in src if ln[:2] in ("p1", "p2")]
    pts = tmp_path / "points.csv"
    pts.write_text("\n".join(head + rows) + "\n")
    ser = tmp_path / "series.csv"
    ser.write_text("point,angle [deg],M [N*m]\n" +
                   "".join(f"p1,{a},{40 + math.sin(math.radians(7 * a))}\n"
                           for a in range(0, 360, 10)))
    out = tmp_path / "rep"
    rc = main(["compare", str(RIG), str(pts), "--series", str(ser), "--out", str(out),
               "--quiet"])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "time series over the shaft angle" in text and "p1" in text
    assert (out / "series.png").is_file() and (out / "series.csv").is_file()
    js = json.loads((out / "report.json").read_text())
    assert js["series"]["series"][0]["point"] == "p1"
    ser.write_text("point,angle [deg],M [bar]\np1,0,1\n")
    assert main(["compare", str(RIG), str(pts), "--series", str(ser), "--out",
                 str(out)]) == 2
    assert "column 'M [bar]'" in capsys.readouterr().err
