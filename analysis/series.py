"""Time series over the shaft angle: model against measurement (pressure and torque ripple).

    series = read_series("ripple.csv", meas)             # docs/measurements.md, "Time series"
    sc = compare_series(rig, meas, series)               # after compare(rig, meas): the rig
    sc.table()                                           #   holds every point's periodic state
    plot_series(sc, "out/compare")                       # overlays and error over the angle

A series file holds, for some of the measured operating points (``point`` column: the
point's name in the operating-point file), samples over the shaft angle (``angle [deg]``, or
time ``t [s]`` converted with the point's speed) of any of the channels ``M`` (shaft torque),
``p_A``, ``p_B``, ``p_HP``, ``p_LP`` (port pressures, the same reference as the rig model:
absolute in hydrospice's rigs), ``Q_A``, ``Q_B``, ``Q_HP``, ``Q_LP`` (port flows). The model
side is one revolution from the point's periodic state (``RigEvaluator.cache``,
``analysis.evaluate``), 360 outputs per revolution, against the model's own shaft angle (the
angle of the port the unit exposes as ``shaft``, modulo 360 deg); the measured angle plus
``# angle_offset:`` is on that scale. The model is interpolated (periodically) at the measured
angles; the error is ``model - measured`` in the channel's unit, and relative to the measured
mean magnitude (``rel``). Per series: RMS and max error, the mean offset, the ripple
(peak-to-peak) measured and modelled, and the phase lag of the model (circular
cross-correlation of the ripples, degrees; > 0: the model lags).

Validation: a file that cannot be used raises ``SeriesError`` (one line,
``file:line: column 'name [unit]': what``); a bad row is excluded with one message
(``file:line: channel: what``) and a series with fewer than ``MIN_SAMPLES`` good samples is
excluded with one message - nothing is used silently.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from hydrospice.ports.errors import HydrospiceError
from hydrospice.ports.units import parse_quantity

from .csvtable import cell_value, column_unit, header_columns, make_unit, read_table, suggest
from .report import _plt, _save

#: channel -> (SI unit, default unit in the file, display unit, factor SI -> display, meaning)
SERIES_CHANNELS = {
    "M": ("N*m", "N*m", "N*m", 1.0, "shaft torque"),
    "p_A": ("Pa", "bar", "bar", 1e-5, "pressure at port A"),
    "p_B": ("Pa", "bar", "bar", 1e-5, "pressure at port B"),
    "p_HP": ("Pa", "bar", "bar", 1e-5, "pressure at the high-pressure port"),
    "p_LP": ("Pa", "bar", "bar", 1e-5, "pressure at the low-pressure port"),
    "Q_A": ("m^3/s", "L/min", "L/min", 6e4, "flow at port A"),
    "Q_B": ("m^3/s", "L/min", "L/min", 6e4, "flow at port B"),
    "Q_HP": ("m^3/s", "L/min", "L/min", 6e4, "flow at the high-pressure port"),
    "Q_LP": ("m^3/s", "L/min", "L/min", 6e4, "flow at the low-pressure port"),
}
#: the abscissa columns: name -> (unit of the values read, default unit, meaning)
_ABSCISSA = {"angle": ("deg", "deg", "the shaft angle"), "t": ("s", "s", "time")}
_KNOWN = ["point", *_ABSCISSA, *SERIES_CHANNELS]
_ALIASES = {"torque": "M", "m_shaft": "M", "theta": "angle", "phi": "angle",
            "shaft_angle": "angle", "time": "t", "id": "point"}
#: a series needs this many good samples (over its revolution)
MIN_SAMPLES = 8
#: model outputs per revolution
N_MODEL = 360


class SeriesError(HydrospiceError):
    """A time-series file that cannot be used at all."""


@dataclass
class Series:
    """One measured trace: a point's channel over the shaft angle (deg, sorted, SI values)."""
    point: str
    channel: str
    angle: np.ndarray
    value: np.ndarray
    lines: list = field(default_factory=list)


@dataclass
class SeriesSet:
    file: str
    series: list
    rejected: list
    metadata: dict

    def __len__(self):
        return len(self.series)


def read_series(path, meas=None) -> SeriesSet:
    """Read and validate a time-series file (docs/measurements.md). ``meas``: the
    operating points (``analysis.measurements.Measurements``) whose names the ``point``
    column refers to, and whose speeds convert ``t [s]`` to angles."""
    table = read_table(path, SeriesError, "time-series file",
                       expect="point, angle [deg], channels ...")
    cols = _series_columns(table)
    meta = {k: v for k, (v, _) in table.metadata.items()}
    offset = 0.0
    if "angle_offset" in meta:
        try:
            offset = math.degrees(parse_quantity(meta["angle_offset"], "rad"))
        except HydrospiceError as e:
            raise SeriesError(f"angle_offset: {e.message}", file=table.file,
                              line=table.metadata["angle_offset"][1]) from None
    rejected: list = []
    buf = _samples(table, cols, meas, offset, rejected)
    series = _series_of(table.file, buf, rejected)
    if not series:
        raise SeriesError("no usable series" + (f" ({rejected[0]})" if rejected else ""),
                          file=table.file)
    return SeriesSet(table.file, series, rejected, meta)


def _series_columns(table) -> dict:
    """name -> (cell index, Unit or None, header cell) of a series file's header."""
    file, line = table.file, table.header_line
    cols = {}
    for c in header_columns(table, _KNOWN, _ALIASES, SeriesError):
        if not c.known:
            close = suggest(c.name, _KNOWN, _ALIASES, n=2, cutoff=0.5)
            raise SeriesError(f"column {c.cell!r}: unknown column" +
                              (f"; did you mean {', '.join(close)}?" if close else
                               f" (known: {', '.join(_KNOWN)})"), file=file, line=line)
        if c.name == "point":
            cols["point"] = (c.index, None, c.cell)
            continue
        target, default, what = _ABSCISSA.get(c.name) or (
            SERIES_CHANNELS[c.name][0], SERIES_CHANNELS[c.name][1], SERIES_CHANNELS[c.name][4])
        cols[c.name] = (c.index, column_unit(c, target, default, what, SeriesError, file, line),
                        c.cell)
    if "point" not in cols:
        raise SeriesError("no 'point' column (the operating point's name in the points file)",
                          file=file, line=line)
    if ("angle" in cols) == ("t" in cols):
        raise SeriesError("give exactly one of 'angle [deg]' and 't [s]'", file=file,
                          line=line)
    if not any(c in cols for c in SERIES_CHANNELS):
        raise SeriesError(f"no channel column ({', '.join(SERIES_CHANNELS)})", file=file,
                          line=line)
    return cols


def _samples(table, cols, meas, offset, rejected) -> dict:
    """(point, channel) -> [(angle deg, value SI, line)] of the good samples; one message per
    bad row or sample in ``rejected``."""
    file, width = table.file, len(table.header)
    speeds, known = {}, None
    if meas is not None:
        d = meas.data
        names = d["point"].astype(str) if "point" in d else \
            pd.Series([f"line{int(r)}" for r in d["row"]])
        known = list(names)
        speeds = {n: float(w) for n, w in zip(names, d["w"])}
    chans = [c for c in SERIES_CHANNELS if c in cols]
    xkey = "angle" if "angle" in cols else "t"
    buf: dict = {}
    for ln, cells in table.rows:
        if len(cells) < width:
            rejected.append(f"{file}:{ln}: the row has {len(cells)} fields, the header "
                            f"{width}; row excluded")
            continue
        pt = cells[cols["point"][0]].strip()
        if not pt:
            rejected.append(f"{file}:{ln}: point: missing value; row excluded")
            continue
        if known is not None and pt not in speeds:
            rejected.append(f"{file}:{ln}: point: unknown point {pt!r} (points of "
                            f"{Path(meas.source).name}: {', '.join(known[:8])}"
                            f"{', ...' if len(known) > 8 else ''}); row excluded")
            continue
        x, why = cell_value(cells[cols[xkey][0]], cols[xkey][1])
        if why:
            rejected.append(f"{file}:{ln}: {xkey}: {why}; row excluded")
            continue
        if xkey == "t":
            if pt not in speeds:
                rejected.append(f"{file}:{ln}: t: a time needs the point's speed (give the "
                                "points file); row excluded")
                continue
            x = math.degrees(abs(speeds[pt]) * x)
        for c in chans:
            v, why = cell_value(cells[cols[c][0]], cols[c][1])
            if why:
                rejected.append(f"{file}:{ln}: {c}: {why}; sample excluded")
                continue
            buf.setdefault((pt, c), []).append(((x + offset) % 360.0, v, ln))
    return buf


def _series_of(file, buf, rejected) -> list:
    """The series of the samples: sorted by angle; a repeated angle or too few samples
    excludes the series with one message."""
    series = []
    for (pt, c), samples in buf.items():
        samples.sort()
        a = np.array([s[0] for s in samples])
        v = np.array([s[1] for s in samples])
        ls = [s[2] for s in samples]
        dup = np.nonzero(np.diff(a) < 1e-9)[0]
        if len(dup):
            rejected.append(f"{file}:{ls[dup[0] + 1]}: {c}: the angle {a[dup[0] + 1]:.6g} deg "
                            f"of point {pt!r} is given twice (line {ls[dup[0]]}); the series "
                            "is excluded")
            continue
        if len(a) < MIN_SAMPLES:
            rejected.append(f"{file}:{ls[0]}: {c}: the series of point {pt!r} has {len(a)} "
                            f"good samples, at least {MIN_SAMPLES} are needed; the series is "
                            "excluded")
            continue
        series.append(Series(pt, c, a, v, ls))
    return series


def write_series(path, rows, channels, metadata=None, units=None):
    """Write a series file: ``rows`` are dicts with point, angle (deg) and SI channel values;
    the file's units are the channels' defaults (``units``: {channel: unit} to override)."""
    units = dict(units or {})
    heads = ["point", "angle [deg]"]
    conv = []
    for c in channels:
        u = units.get(c, SERIES_CHANNELS[c][1])
        heads.append(f"{c} [{u}]")
        conv.append(make_unit(u, SERIES_CHANNELS[c][0]))
    with open(path, "w", newline="") as f:
        for k, v in (metadata or {}).items():
            f.write(f"# {k}: {v}\n")
        w = csv.writer(f)
        w.writerow(heads)
        for r in rows:
            w.writerow([r["point"], f"{r['angle']:.6g}"] +
                       [f"{u.from_si(r[c]):.10g}" for c, u in zip(channels, conv)])


# ============================================================================ the model side
def model_outputs(rig, meas_row) -> dict:
    """Model quantity per series channel at a point (``RigEvaluator.channel_sources``: the
    point's mode and direction decide which port is the high-pressure one)."""
    return rig.channel_sources(meas_row)


def model_revolution(rig, key, pt, channels) -> tuple[np.ndarray, dict]:
    """One revolution from point ``key``'s periodic state (after ``rig.evaluate``): the
    unit's shaft angle (deg, modulo 360) and the channels' model traces (SI; volume flows,
    the torque with the sign of the point's mean torque: positive)."""
    return rig.revolution(key, pt, channels, n=N_MODEL)


def _periodic_interp(a_model, y_model, a):
    order = np.argsort(a_model[:-1])             # the last sample repeats the first angle
    am, ym = a_model[:-1][order], y_model[:-1][order]
    return np.interp(a, am, ym, period=360.0)


def _lag(a, e_meas, e_model):
    """Phase lag (deg) of the model's ripple behind the measured one, by circular
    cross-correlation on a 0.25 deg grid (> 0: the model lags)."""
    g = np.arange(0.0, 360.0, 0.25)
    u = np.interp(g, a, e_meas, period=360.0)
    v = np.interp(g, a, e_model, period=360.0)
    u, v = u - u.mean(), v - v.mean()
    if not (np.any(u) and np.any(v)):
        return 0.0
    c = np.fft.irfft(np.fft.rfft(v) * np.conj(np.fft.rfft(u)), len(g))
    k = int(np.argmax(c))
    lag = g[k] if g[k] <= 180 else g[k] - 360.0
    return float(lag)


@dataclass
class SeriesComparison:
    """Per series: measured samples, the model at those angles, the error; ``traces``: the
    model's full revolution (for the overlays)."""
    rows: list                      # one dict per series (summary)
    samples: dict                   # (point, channel) -> DataFrame angle, measured, model, err
    traces: dict                    # (point, channel) -> (angle, model) over the revolution
    label: str = "model"
    rejected: list = field(default_factory=list)

    def table(self) -> pd.DataFrame:
        return pd.DataFrame(self.rows)

    def to_json(self) -> dict:
        out = []
        for r in self.rows:
            k = (r["point"], r["channel"])
            s = self.samples[k]
            f = SERIES_CHANNELS[r["channel"]][3]
            out.append({**{a: (float(b) if isinstance(b, (float, np.floating)) else b)
                           for a, b in r.items()},
                        "angle_deg": s["angle"].round(6).tolist(),
                        "measured": (s["measured"] * f).tolist(),
                        "model": (s["model"] * f).tolist(),
                        "error": (s["error"] * f).tolist()})
        return {"label": self.label, "series": out, "rejected": list(self.rejected)}


def compare_series(rig, meas, sset: SeriesSet, label="model") -> SeriesComparison:
    """Model against every measured series (the rig must have been evaluated at the
    measured points: ``compare`` does it)."""
    d = meas.data
    names = list(d["point"].astype(str)) if "point" in d else \
        [f"line{int(r)}" for r in d["row"]]
    index = {n: i for i, n in enumerate(names)}
    by_point: dict = {}
    for s in sset.series:
        by_point.setdefault(s.point, []).append(s)
    rows, samples, traces, rejected = [], {}, {}, list(sset.rejected)
    for ptname, ss in by_point.items():
        if ptname not in index:
            rejected.append(f"{Path(sset.file).name}:{ss[0].lines[0]}: point: unknown point "
                            f"{ptname!r}; the series is excluded")
            continue
        i = index[ptname]
        pt = d.iloc[i]
        chans = [s.channel for s in ss]
        avail = model_outputs(rig, pt)
        missing = [c for c in chans if c not in avail]
        for c in missing:
            rejected.append(f"{Path(sset.file).name}: {c}: the rig model has no output for "
                            f"{SERIES_CHANNELS[c][4]}; the series of point {ptname!r} is "
                            "excluded")
        ss = [s for s in ss if s.channel in avail]
        if not ss:
            continue
        # RigEvaluator.evaluate keys its periodic states by the point's position
        ang, mod = model_revolution(rig, i, pt, [s.channel for s in ss])
        for s in ss:
            ym = _periodic_interp(ang, mod[s.channel], s.angle)
            err = ym - s.value
            mean = float(np.mean(s.value))
            scale = abs(mean) if mean else float(np.ptp(s.value)) or 1.0
            f = SERIES_CHANNELS[s.channel][3]
            samples[(ptname, s.channel)] = pd.DataFrame(
                {"angle": s.angle, "measured": s.value, "model": ym, "error": err,
                 "rel": err / scale})
            traces[(ptname, s.channel)] = (ang, mod[s.channel])
            rows.append({
                "point": ptname, "channel": s.channel, "unit": SERIES_CHANNELS[s.channel][2],
                "n [rpm]": float(pt["n_rpm"]), "dp [bar]": float(pt["dp"]) / 1e5,
                "samples": int(len(s.angle)),
                "rms_error": float(np.sqrt(np.mean(err ** 2))) * f,
                "max_abs_error": float(np.max(np.abs(err))) * f,
                "mean_offset": float(np.mean(err)) * f,
                "rms_rel_error [%]": float(np.sqrt(np.mean((err / scale) ** 2))) * 100,
                "ripple_measured": float(np.ptp(s.value)) * f,
                "ripple_model": float(np.ptp(ym)) * f,
                "lag [deg]": _lag(s.angle, s.value, ym)})
    return SeriesComparison(rows, samples, traces, label, rejected)


def plot_series(sc: SeriesComparison, out, stem="series") -> list[Path]:
    """Per series: the overlay model vs measurement over the shaft angle (top) and the error
    (bottom), one column per series; PNG and SVG."""
    plt = _plt()
    keys = [(r["point"], r["channel"]) for r in sc.rows]
    if not keys:
        return []
    ncol = min(len(keys), 3)
    nrow = math.ceil(len(keys) / ncol)
    fig, axes = plt.subplots(2 * nrow, ncol, figsize=(5.2 * ncol, 5.4 * nrow), squeeze=False,
                             gridspec_kw={"height_ratios": [2, 1] * nrow})
    for j, k in enumerate(keys):
        r, c = divmod(j, ncol)
        ax, ax2 = axes[2 * r, c], axes[2 * r + 1, c]
        s = sc.samples[k]
        a, ym = sc.traces[k]
        ch = k[1]
        _, _, du, f, what = SERIES_CHANNELS[ch]
        o = np.argsort(a[:-1])
        ax.plot(a[:-1][o], ym[:-1][o] * f, "-", lw=1.2, label=sc.label)
        ax.plot(s["angle"], s["measured"] * f, ".", ms=3, color="k", label="measured")
        ax.set_title(f"{what}, point {k[0]}", fontsize=9)
        ax.set_ylabel(f"{ch} [{du}]")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        ax2.plot(s["angle"], s["error"] * f, "-", lw=1.0, color="C3")
        ax2.axhline(0, color="0.5", lw=0.8)
        ax2.set_ylabel(f"error [{du}]")
        ax2.set_xlabel("shaft angle [deg]")
        ax2.grid(alpha=0.3)
        for x in (ax, ax2):
            x.set_xlim(0, 360)
    for j in range(len(keys), nrow * ncol):
        r, c = divmod(j, ncol)
        axes[2 * r, c].set_visible(False)
        axes[2 * r + 1, c].set_visible(False)
    fig.tight_layout()
    return _save(fig, Path(out), stem)
