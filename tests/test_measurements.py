"""Measurement files: the CSV format, units in the header, one clear message per bad row
(file:line, column, what), bad rows excluded, efficiencies from raw data (efficiency.py)."""
import math
from pathlib import Path

import pytest

from hydrospice.analysis.measurements import (MeasurementError, Point, load_measurements,
                                              write_measurements)
from hydrospice.library.bentaxis import efficiency as eff

DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="module")
def bad():
    return load_measurements(DATA / "measurements_bad.csv")


def _msg(ms, line):
    m = [str(e) for e in ms.rejected if e.line == line]
    assert len(m) == 1, (line, [str(e) for e in ms.rejected])
    return m[0]


def test_good_rows_are_used_with_si_units(bad):
    ids = [p.id for p in bad.points]
    assert ids == ["ok1", "cell"]
    p = bad.points[0]
    assert p.w == pytest.approx(1000 * math.pi / 30)
    assert p.dp == pytest.approx(200e5)
    assert p.high_port == "B" and p.p_B == pytest.approx(201e5)
    assert p.V_frac == pytest.approx(1.0)
    assert p.eta_v == pytest.approx(0.985) and p.eta_hm == pytest.approx(0.965)   # 96.5 %
    assert p.source == {"eta_v": "given", "eta_hm": "given"}
    c = bad.points[1]                     # a cell with its own unit: "150 bar"
    assert c.p_B == pytest.approx(150e5) and c.V_frac == pytest.approx(0.75)


def test_each_bad_row_has_one_message_naming_file_line_column(bad):
    f = str(DATA / "measurements_bad.csv")
    assert _msg(bad, 6) == f"{f}:6: eta_v: NaN ('NaN')"
    assert _msg(bad, 7) == f"{f}:7: eta_v: missing value"
    assert _msg(bad, 8) == f"{f}:8: eta_v: efficiency 1.35 outside (0, 1.2)"
    assert _msg(bad, 9) == f"{f}:9: eta_hm: efficiency -0.05 outside (0, 1.2)"
    m = _msg(bad, 10)
    assert m.startswith(f"{f}:10: p_B: unit error: '25 m' has dimension [length]")
    assert "expected Pa" in m
    assert _msg(bad, 11) == (f"{f}:11: mode, n, dp, V_frac: duplicate of the point at line 4 "
                             "(motor n=1000 rpm dp=200 bar V=100 %); the row is excluded")
    assert _msg(bad, 12).startswith(f"{f}:12: V_frac, eta_v, eta_hm: missing column(s): the "
                                    "row has 5 fields, the header 8")
    assert _msg(bad, 13) == f"{f}:13: mode: unknown mode 'turbine' (motor or pump)"
    assert _msg(bad, 14) == f"{f}:14: n: zero speed (efficiencies undefined)"
    assert _msg(bad, 15) == f"{f}:15: n: not a number ('fast')"
    # conflicting duplicates: both rows go, each message points at the other
    assert "conflicting duplicate of the point at line 5" in _msg(bad, 16)
    assert "conflicting duplicate of the point at line 16" in _msg(bad, 5)
    assert sorted(e.line for e in bad.rejected) == list(range(5, 17))


def test_several_problems_of_one_row_are_one_message(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text("mode,n [rpm],dp [bar],eta_v,eta_hm\nmotor,nan,100,1.5,\n")
    ms = load_measurements(f)
    assert not ms.points
    (e,) = ms.rejected
    assert e.columns == ["n", "eta_hm"] or e.columns == ["n", "eta_hm", "eta_v"]
    assert str(e).startswith(f"{f}:2: n, eta_hm")
    assert "n: NaN ('nan')" in str(e) and "eta_hm: missing value" in str(e)


def test_efficiencies_from_raw_data_use_efficiency_py():
    ms = load_measurements(DATA / "measurements_raw_motor.csv")
    assert not ms.rejected and len(ms.points) == 3
    p = ms.points[0]
    V_g = 61e-6
    w = 1000 * math.pi / 30
    Q_B = 62.0 / 6e4
    M = 186.0
    dp = 200e5
    assert p.source == {"eta_v": "raw", "eta_hm": "raw", "eta_t": "raw"}
    assert p.eta_v == pytest.approx(eff.eta_v("motor", Q_B, w, V_g), rel=1e-12)
    assert p.eta_hm == pytest.approx(eff.eta_hm("motor", M, dp, V_g), rel=1e-12)
    assert p.eta_t == pytest.approx(p.eta_v * p.eta_hm, rel=1e-12)
    assert p.raw["T_oil"] == pytest.approx(318.15)                  # degC -> K
    assert p.raw["eta_v_drain"] == pytest.approx(
        eff.eta_v_drain("motor", 1.45 / 6e4, w, V_g), rel=1e-12)
    p3 = ms.points[2]                                                # half displacement
    assert p3.eta_v == pytest.approx(eff.eta_v("motor", 15.6 / 6e4, 500 * math.pi / 30,
                                               0.5 * V_g), rel=1e-12)


@pytest.mark.parametrize("header, what", [
    ("mode,n [bar],dp [bar],eta_v", "column 'n [bar]': unit 'bar' has dimension"),
    ("mode,n [rpm],dp [barr],eta_v", "column 'dp [barr]': unknown unit 'barr'"),
    ("mode,dp [bar],eta_v", "no column for the speed: expected 'n [rpm]'"),
    ("mode,n [rpm],p_A [bar],eta_v", "no pressure columns: expected 'dp [bar]' or both "
                                     "'p_A [bar]' and 'p_B [bar]' (missing p_B)"),
    ("mode,n [rpm],dp [bar]", "no efficiency data"),
    ("mode,n [rpm],dp [bar],M [N*m]", "raw flows / torque need the geometric displacement"),
    ("mode,n [rpm],n [rpm],dp [bar],eta_v", "column 'n' appears twice"),
])
def test_header_errors_stop_the_file_with_file_and_line(tmp_path, header, what):
    f = tmp_path / "m.csv"
    f.write_text(f"# a comment\n{header}\nmotor,1000,100,0.9\n")
    with pytest.raises(MeasurementError) as ei:
        load_measurements(f)
    assert str(ei.value).startswith(f"{f}:2: ")
    assert what in str(ei.value)


def test_dp_only_file_mode_from_metadata_and_unknown_column_warned(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text("# mode: pump\nn [rpm],dp [bar],V_frac,eta_v,eta_hmm\n1500,250,0.75,0.95,1\n")
    ms = load_measurements(f)
    (p,) = ms.points
    assert p.mode == "pump" and p.dp == pytest.approx(250e5) and p.V_frac == 0.75
    assert p.eta_hm is None
    assert any("eta_hmm" in w and "did you mean eta_hm" in w for w in ms.warnings)


def test_write_then_read_round_trip(tmp_path):
    pts = [Point("x", 0, "a", "motor", 1000 * math.pi / 30, 200e5, 0.5, p_A=1e5, p_B=201e5,
                 high_port="B", eta_v=0.97, eta_hm=0.95, set="calibration")]
    f = write_measurements(tmp_path / "m.csv", pts)
    (q,) = load_measurements(f).points
    assert q.id == "a" and q.set == "calibration" and q.V_frac == pytest.approx(0.5)
    assert q.w == pytest.approx(pts[0].w) and q.dp == pytest.approx(200e5)
    assert q.eta_v == pytest.approx(0.97) and q.eta_hm == pytest.approx(0.95)


def test_missing_file_is_a_measurement_error(tmp_path):
    with pytest.raises(MeasurementError, match="not found"):
        load_measurements(tmp_path / "nope.csv")


# ----------------------------------------------------------------------------- one grammar
def test_points_and_series_files_share_one_header_grammar(tmp_path):
    """analysis.csvtable: the same header cells, aliases, units and messages for the points
    file and the time-series file."""
    from hydrospice.analysis.series import SeriesError, read_series
    cases = [("Torque [bar]", "column 'Torque [bar]': unit 'bar' has dimension"),
             ("M [barr]", "column 'M [barr]': unknown unit 'barr'"),
             ("M (N*m)", "column 'M (N*m)': expected 'name' or 'name [unit]'")]
    for cell, what in cases:
        f = tmp_path / "m.csv"
        f.write_text(f"mode,n [rpm],dp [bar],eta_v,{cell}\nmotor,1000,100,0.9,1\n")
        with pytest.raises(MeasurementError) as e1:
            load_measurements(f)
        s = tmp_path / "s.csv"
        s.write_text(f"point;angle [deg];{cell}\na;0;1\n")          # ';' as the separator
        with pytest.raises(SeriesError) as e2:
            read_series(s)
        assert str(e1.value).startswith(f"{f}:1: {what}")
        assert str(e2.value).startswith(f"{s}:1: {what}")


def test_series_cells_use_the_same_cell_parser(tmp_path):
    """A series cell may carry its own unit, NaN is named as such (the points file's rules)."""
    from hydrospice.analysis.series import read_series
    f = tmp_path / "s.csv"
    rows = [f"a,{k * 30},{100 + k}" for k in range(10)] + ["a,305,1.5 kN*m", "a,310,NaN",
                                                          "a,315,3 bar"]
    f.write_text("point,theta [deg],Torque [N*m]\n" + "\n".join(rows) + "\n")
    ss = read_series(f)
    (s,) = ss.series
    assert s.channel == "M" and len(s.angle) == 11 and s.value[-1] == pytest.approx(1500.0)
    assert f"{f}:13: M: NaN ('NaN'); sample excluded" in ss.rejected
    assert any(m.startswith(f"{f}:14: M: unit error: '3 bar' has dimension") for m in ss.rejected)


def test_a_frame_goes_through_the_same_row_rules():
    """measurements_from_frame (points built in code) uses the file's row validator: one
    message per bad row, the row excluded, duplicates too; efficiencies are optional."""
    import numpy as np
    import pandas as pd
    from hydrospice.analysis.measurements import measurements_from_frame
    df = pd.DataFrame({"point": list("abcdef"),
                       "mode": ["motor", "turbine", "pump", "motor", "motor", "Motor"],
                       "n_rpm": [1000, 1000, 0, 1500, np.nan, 1000], "dp": [1e7] * 6,
                       "eta_v": [0.9, 0.9, 0.9, 1.5, 0.9, 0.9]})
    m = measurements_from_frame(df, source="pts")
    assert list(m.data["point"]) == ["a"] and m.rejected == 5
    assert m.excluded == ["pts:3: mode: unknown mode 'turbine' (motor or pump)",
                          "pts:4: n: zero speed (efficiencies undefined)",
                          "pts:5: eta_v: efficiency 1.5 outside (0, 1.2)",
                          "pts:6: n: missing value",
                          "pts:7: mode, n, dp, V_frac: duplicate of the point at line 2 "
                          "(motor n=1000 rpm dp=100 bar V=100 %); the row is excluded"]
    only = measurements_from_frame(pd.DataFrame({"n_rpm": [1000.0], "dp": [1e7]}))
    assert only.data["w"].iat[0] == pytest.approx(1000 * math.pi / 30) and not only.excluded
    with pytest.raises(MeasurementError, match="no usable operating point"):
        measurements_from_frame(pd.DataFrame({"n_rpm": [0.0], "dp": [1e7]}))


def test_one_reader_behind_every_import_path():
    """calibration and compare re-export the analysis reader (no second implementation)."""
    import hydrospice.analysis.compare as C
    import hydrospice.analysis.measurements as M
    import hydrospice.calibration as cal
    import hydrospice.calibration.measurements as CM
    assert CM.load_measurements is M.load_measurements is cal.load_measurements
    assert CM.Point is M.Point and CM.MeasurementSet is M.MeasurementSet
    assert C.read_measurements is M.read_measurements and C.Measurements is M.Measurements
    assert C.measurements_from_frame is M.measurements_from_frame
    assert not hasattr(C, "read_measurements_csv")
