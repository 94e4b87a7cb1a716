"""Model against measurements on every measured operating point: the relative errors per
channel (``compare``), their tables and summaries (``Comparison``), the report (tables,
error maps, residual plots, HTML and JSON: ``write_compare_report``) and a console summary.

    cmp = compare(rig, meas)             # rig: analysis.evaluate.RigEvaluator (compare.open_rig)
    cmp.errors                           # DataFrame: relative error model / measured - 1
    write_compare_report(cmp, "out/compare")
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from hydrospice.library.bentaxis import efficiency as eff

from .measurements import CHANNELS, ETAS, Measurements
from .report import _f, _slug, html_page, plot_error_maps, plot_residuals
from .series import plot_series


@dataclass
class Comparison:
    """Per point: measured, model and relative error (model / measured - 1) of each channel."""
    points: pd.DataFrame          # operating points (SI)
    model: pd.DataFrame           # model outputs
    measured: pd.DataFrame        # measured channels (with computed efficiencies)
    errors: pd.DataFrame          # relative errors, one column per channel
    channels: list
    threshold: float
    label: str = "model"
    params: dict = field(default_factory=dict)

    def summary(self) -> pd.DataFrame:
        e = self.errors[self.channels]
        return pd.DataFrame({"RMS [%]": np.sqrt((e ** 2).mean()) * 100,
                             "mean [%]": e.mean() * 100,
                             "max |.| [%]": e.abs().max() * 100,
                             "points": e.notna().sum()})

    def beyond(self, threshold=None) -> pd.DataFrame:
        th = self.threshold if threshold is None else threshold
        e = self.errors[self.channels]
        bad = (e.abs() > th).any(axis=1)
        cols = ["mode", "n_rpm", "dp", "V_frac"]
        out = self.points.loc[bad, [c for c in cols if c in self.points]].copy()
        out["dp"] = out["dp"] / 1e5
        for c in self.channels:
            out[c + " [%]"] = e.loc[bad, c] * 100
        return out

    def table(self) -> pd.DataFrame:
        """One row per point: operating point, then measured / model / error per channel,
        in display units."""
        t = pd.DataFrame({"row": self.points.get("row"), "mode": self.points["mode"],
                          "n [rpm]": self.points["n_rpm"], "dp [bar]": self.points["dp"] / 1e5})
        if self.points["V_frac"].notna().any():
            t["V_frac"] = self.points["V_frac"]
        for c in self.channels:
            u, f = CHANNELS[c]
            t[f"{c} meas [{u}]"] = self.measured[c] * f
            t[f"{c} model [{u}]"] = self.model[c] * f
            t[f"{c} err [%]"] = self.errors[c] * 100
        return t

    def to_json(self) -> dict:
        pts = []
        for i in range(len(self.points)):
            pt = self.points.iloc[i]
            d = {"row": int(pt.get("row", i + 2)), "mode": pt["mode"], "n_rpm": float(pt["n_rpm"]),
                 "dp_bar": float(pt["dp"]) / 1e5,
                 "V_frac": None if not np.isfinite(pt["V_frac"]) else float(pt["V_frac"])}
            for c in self.channels:
                d[c] = {"measured": _f(self.measured[c].iat[i]), "model": _f(self.model[c].iat[i]),
                        "rel_error": _f(self.errors[c].iat[i])}
            d["converged"] = bool(self.model["converged"].iat[i])
            pts.append(d)
        s = self.summary()
        return {"label": self.label, "threshold": self.threshold, "params": self.params,
                "summary": {c: {k: _f(v) for k, v in s.loc[c].items()} for c in self.channels},
                "points": pts}


def measured_channels(meas: Measurements, V_g: np.ndarray) -> pd.DataFrame:
    """Measured channels, with efficiencies computed from flows and torque where the file
    gives only those (definitions of ``library/bentaxis/efficiency.py``)."""
    d = meas.data
    out = pd.DataFrame(index=d.index)
    for c in ("Q_HP", "Q_LP", "Q_dr", "M"):
        if c in d:
            out[c] = d[c]
    mode = d["mode"].to_numpy()
    w, dp = d["w"].to_numpy(), d["dp"].to_numpy()

    def each(fn, *cols):
        return np.array([fn(mode[i], *[c[i] for c in cols]) for i in range(len(d))], float)

    for c in ETAS:
        if c in d and d[c].notna().any():
            out[c] = d[c]
    if "eta_v" not in out and "Q_HP" in out:
        out["eta_v"] = each(eff.eta_v, out["Q_HP"].to_numpy(), w, V_g)
    if "eta_hm" not in out and "M" in out:
        out["eta_hm"] = each(eff.eta_hm, out["M"].to_numpy(), dp, V_g)
    if "eta_t" not in out and "Q_HP" in out and "M" in out:
        out["eta_t"] = each(eff.eta_t, out["Q_HP"].to_numpy(), out["M"].to_numpy(), w, dp)
    return out


def compare(rig, meas: Measurements, params: dict | None = None, *,
            threshold: float = 0.01, label: str = "model", points=None) -> Comparison:
    """Evaluate ``rig`` (an ``analysis.evaluate.RigEvaluator``: ``rig.evaluate(points, params)``
    gives the model's channels and ``V_g`` per point) at every measured point and compare
    (relative errors)."""
    pts = meas.data if points is None else points
    res = rig.evaluate(pts, params)
    V_g = res["V_g"].to_numpy()
    mc = measured_channels(meas, V_g)
    chans = [c for c in CHANNELS if c in mc and mc[c].notna().any()]
    err = pd.DataFrame({c: res[c] / mc[c] - 1 for c in chans}, index=pts.index)
    return Comparison(pts, res, mc, err, chans, threshold, label, dict(params or {}))


def write_compare_report(cmps, out, title="Model against measurements", notes=(),
                         series=None) -> dict:
    """Tables (CSV), error maps and residual plots (PNG + SVG), report.html and
    report.json for one comparison or a before / after list (side by side). ``series``: a
    ``analysis.series.SeriesComparison`` (time series over the shaft angle: overlays and
    the error over the angle, ``series.png/svg``, ``series.csv``, and ``series`` in the
    JSON)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cmps = cmps if isinstance(cmps, (list, tuple)) else [cmps]
    files = {}
    sections = [("", [f"<p>{n}</p>" for n in notes])] if notes else []
    summ = []
    for c in cmps:
        s = c.summary().reset_index().rename(columns={"index": "channel"})
        s.insert(0, "model", c.label)
        summ.append(s)
        tab = c.table()
        f = out / f"errors_{_slug(c.label)}.csv"
        tab.to_csv(f, index=False, float_format="%.6g")
        files[f"errors_{c.label}"] = f
    sections.append(("Errors (relative: model / measured - 1)", pd.concat(summ)))
    maps = plot_error_maps(cmps, out)
    res = plot_residuals(cmps, out)
    files["maps"], files["residuals"] = maps, res
    sections.append(("Error maps over (n, dp)", maps[0]))
    sections.append(("Residual against speed and pressure", res[0]))
    for c in cmps:
        b = c.beyond()
        sections.append((f"{c.label}: points beyond {c.threshold * 100:g} %",
                         b if len(b) else "<p>none</p>"))
        sections.append((f"{c.label}: every point", c.table()))
    doc = {"comparisons": [c.to_json() for c in cmps]}
    if series is not None:
        figs = plot_series(series, out)
        files["series"] = figs
        st = series.table()
        f = out / "series.csv"
        st.to_csv(f, index=False, float_format="%.6g")
        files["series_table"] = f
        sections.append(("Time series over the shaft angle: model against measurement "
                         "(error = model - measured)", [st] + (figs[:1] if figs else [])))
        if series.rejected:
            sections.append(("Time series: excluded", "<ul>" + "".join(
                f"<li>{m}</li>" for m in series.rejected) + "</ul>"))
        doc["series"] = series.to_json()
    html = out / "report.html"
    html.write_text(html_page(title, sections))
    js = out / "report.json"
    js.write_text(json.dumps(doc, indent=1))
    files["html"], files["json"] = html, js
    return files


def format_summary(cmps) -> str:
    """Plain-text table of RMS / max relative errors per channel for one or more comparisons."""
    cmps = cmps if isinstance(cmps, (list, tuple)) else [cmps]
    chans = cmps[0].channels
    w = max(8, max(len(c.label) for c in cmps)) + 2
    lines = ["RMS / max |relative error| [%]",
             " " * w + "".join(f"{c:>17s}" for c in chans)]
    for c in cmps:
        s = c.summary()
        lines.append(f"{c.label:<{w}s}" + "".join(
            f"  {s.loc[ch, 'RMS [%]']:6.3f} /{s.loc[ch, 'max |.| [%]']:7.3f}" if ch in s.index
            else " " * 17 for ch in chans))
    return "\n".join(lines)
