"""Measured operating points of a pump or motor, one CSV row per point: the one reader and
validator of measurements (format and messages: docs/measurements.md), for compare,
diagnose and calibrate.

    # V_g_max: 61.3 cm^3           <- optional metadata lines "# key: value" before the header
    point,mode,n [rpm],p_A [bar],p_B [bar],V_frac [%],Q_A [L/min],Q_B [L/min],M [N*m],T_oil [degC]
    c1,motor,1000,1.0,201.0,100,60.1,61.0,185.2,45

The grammar (lines, metadata, header cells ``name [unit]``, pint units, cells with their own
unit) is ``analysis.csvtable``, shared with the time series (``analysis.series``); values are
SI after reading. Efficiencies are given (eta_v, eta_hm, eta_t) or computed from the raw
flows and torque with ``library.bentaxis.efficiency``. A header problem raises
:class:`MeasurementError` (``file:line: column ...: what``); a bad row gives ONE
:class:`RowError` (every problem of the row) and is excluded, never used silently.

Two views: ``load_measurements`` -> :class:`MeasurementSet` of :class:`Point` (calibration);
``read_measurements`` -> :class:`Measurements`, an SI frame (compare, diagnose);
``measurements_from_frame`` checks a frame built in code with the same row rules.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from hydrospice.library.bentaxis import efficiency as eff
from hydrospice.ports.errors import HydrospiceError
from hydrospice.ports.units import parse_quantity

from .csvtable import (cell_value, column_unit, header_columns, header_units, read_table,
                       suggest, text_column)

__all__ = ["MeasurementError", "RowError", "Point", "MeasurementSet", "load_measurements",
           "write_measurements", "COLUMNS", "ALIASES", "ETA_RANGE", "Measurements", "CHANNELS",
           "ETAS", "read_measurements", "measurements_from_set", "measurements_from_frame",
           "write_frame"]

#: admissible efficiencies: open interval (the seed's measured values are below 1; up to
#: 1.2 tolerates measurement scatter near 1 - anything outside is a wrong column or unit)
ETA_RANGE = (0.0, 1.2)

#: known columns: name -> (SI unit, default unit when the header gives none, description)
COLUMNS = {
    "point": (None, None, "point name (free text)"),
    "mode": (None, None, "motor or pump"),
    "set": (None, None, "calibration, validation, both or exclude (optional)"),
    "n": ("rad/s", "rpm", "shaft speed"),
    "dp": ("Pa", "bar", "pressure difference |p_HP - p_LP| at the unit's ports"),
    "p_A": ("Pa", "bar", "pressure at port A"),
    "p_B": ("Pa", "bar", "pressure at port B"),
    "p_dr": ("Pa", "bar", "drain (case) pressure"),
    "V_frac": ("1", "1", "displacement fraction V / V_max (1 or 100 %: full displacement)"),
    "eta_v": ("1", "1", "volumetric efficiency"),
    "eta_hm": ("1", "1", "hydro-mechanical efficiency"),
    "eta_t": ("1", "1", "total efficiency"),
    "Q_A": ("m^3/s", "L/min", "flow at port A (magnitude)"),
    "Q_B": ("m^3/s", "L/min", "flow at port B (magnitude)"),
    "Q_dr": ("m^3/s", "L/min", "drain flow (magnitude)"),
    "M": ("N*m", "N*m", "shaft torque (magnitude)"),
    "T_oil": ("K", "degC", "tank oil temperature"),
    "T_A": ("K", "degC", "temperature at port A"),
    "T_B": ("K", "degC", "temperature at port B"),
    "T_dr": ("K", "degC", "drain temperature"),
}
#: other spellings accepted in the header
ALIASES = {"speed": "n", "n_rpm": "n", "delta_p": "dp", "deltap": "dp", "V": "V_frac",
           "displacement": "V_frac", "torque": "M", "M_torque": "M", "Q_drain": "Q_dr",
           "T": "T_oil", "eta_vol": "eta_v", "eta_hydromechanical": "eta_hm", "id": "point"}
TEXT_COLUMNS = ("point", "mode", "set")
SETS = ("calibration", "validation", "both", "exclude")
MODES = ("motor", "pump")
METADATA = {"V_g_max": "m^3", "mode": None, "high_port": None, "p_low": "Pa"}
RAW = ("Q_A", "Q_B", "Q_dr", "M", "T_oil", "T_A", "T_B", "T_dr", "p_dr")
ETAS = ("eta_v", "eta_hm", "eta_t")
#: channels of a ``Measurements`` frame, in display order, with display unit and factor from SI
CHANNELS = {
    "eta_v": ("%", 100.0), "eta_hm": ("%", 100.0), "eta_t": ("%", 100.0),
    "Q_HP": ("L/min", 6e4), "Q_LP": ("L/min", 6e4), "Q_dr": ("L/min", 6e4),
    "M": ("N*m", 1.0),
}
_KEY_COLUMNS = ["mode", "n", "dp", "V_frac"]


class MeasurementError(HydrospiceError):
    """A measurement file that cannot be used at all (I/O, header, metadata)."""


@dataclass
class RowError:
    """One bad row: where, which column(s), what is wrong."""
    file: str
    line: int
    columns: list
    message: str

    def __str__(self):
        cols = ", ".join(self.columns)
        return f"{self.file}:{self.line}: {cols + ': ' if cols else ''}{self.message}"


@dataclass
class Point:
    """One measured operating point, SI units (w in rad/s, pressures in Pa, flows m^3/s)."""
    file: str
    line: int
    id: str
    mode: str
    w: float                   # signed shaft speed, rad/s
    dp: float                  # |p_HP - p_LP|, Pa (> 0)
    V_frac: float = 1.0
    p_A: float | None = None
    p_B: float | None = None
    high_port: str | None = None    # 'A' or 'B' when the port pressures are given
    eta_v: float | None = None
    eta_hm: float | None = None
    eta_t: float | None = None
    source: dict = field(default_factory=dict)   # eta name -> 'given' | 'raw'
    raw: dict = field(default_factory=dict)      # Q_A, Q_B, Q_dr, M, T_*, p_dr (SI)
    set: str | None = None

    @property
    def n_rpm(self) -> float:
        return self.w * 30.0 / math.pi

    @property
    def p_high(self):
        return {"A": self.p_A, "B": self.p_B}.get(self.high_port)

    @property
    def p_low(self):
        return {"A": self.p_B, "B": self.p_A}.get(self.high_port)

    def key(self) -> tuple:
        """The operating point, rounded (duplicates are points with equal keys)."""
        return (self.mode, round(abs(self.n_rpm), 3), round(self.dp / 1e5, 4),
                round(self.V_frac, 5))

    def label(self) -> str:
        return (f"{self.mode} n={abs(self.n_rpm):.6g} rpm dp={self.dp / 1e5:.6g} bar "
                f"V={100 * self.V_frac:.4g} %")

    def eta(self, name: str):
        return getattr(self, name)


@dataclass
class MeasurementSet:
    file: str
    points: list[Point]
    rejected: list[RowError]
    warnings: list[str]
    metadata: dict
    columns: list[str]

    def report(self) -> str:
        return "\n".join([f"{self.file}: {len(self.points)} points used, "
                          f"{len(self.rejected)} rows rejected"]
                         + [f"  rejected: {e}" for e in self.rejected]
                         + [f"  warning: {w}" for w in self.warnings])

    def __len__(self):
        return len(self.points)


# ============================================================================ reading
def load_measurements(path, *, V_g_max: float | None = None, mode: str | None = None,
                      high_port: str | None = None, p_low: float | None = None,
                      display: str | None = None) -> MeasurementSet:
    """Read and validate a measurement CSV (docs/measurements.md).

    Keyword arguments give defaults for metadata the file does not state: ``V_g_max``
    (m^3, needed to compute efficiencies from raw data), ``mode`` (when there is no mode
    column), ``high_port`` ('A' or 'B', for dp-only files), ``p_low`` (Pa, for dp-only files).
    """
    table = read_table(path, MeasurementError, "measurement file", display,
                       expect="and no data")
    file = table.file
    meta = {"V_g_max": V_g_max, "mode": mode, "high_port": high_port, "p_low": p_low}
    for k, (v, line) in table.metadata.items():
        if k in METADATA:
            meta[k] = _metadata(k, v, file, line)
    cols, units, warnings = _header(table)
    have = set(cols)
    _check_columns(have, meta, file, table.header_line)
    if "V_frac" not in have:
        warnings.append(f"{file}:{table.header_line}: no column V_frac: every point at full "
                        "displacement (100 %)")
    points, rejected = [], []
    for line, cells in table.rows:
        pt, err = _row(file, line, cells, cols, units, meta, have)
        if err is not None:
            rejected.append(err)
        else:
            points.append(pt)
    points, rejected = _drop_duplicates(points, rejected)
    return MeasurementSet(file, points, rejected, warnings, meta, cols)


def _header(table):
    """(column names, their Unit or None, warnings): unknown columns are ignored with a
    warning naming the closest known ones."""
    file, line = table.file, table.header_line
    cols, units, warnings = [], [], []
    for c in header_columns(table, COLUMNS, ALIASES, MeasurementError):
        cols.append(c.name)
        if not c.known:
            close = suggest(c.name, COLUMNS, ALIASES)
            warnings.append(f"{file}:{line}: column {c.cell!r} is not a known column and is "
                            f"ignored" + (f" (did you mean {', '.join(close)}?)" if close else ""))
            units.append(None)
        elif c.name in TEXT_COLUMNS:
            text_column(c, MeasurementError, file, line)
            units.append(None)
        else:
            si, default, what = COLUMNS[c.name]
            units.append(column_unit(c, si, default, what, MeasurementError, file, line))
    return cols, units, warnings


def _check_columns(have, meta, file, line):
    """The columns a file needs (raises MeasurementError at the header line)."""
    def fail(msg, at=line):
        raise MeasurementError(msg, file=file, line=at)
    if "n" not in have:
        fail("no column for the speed: expected 'n [rpm]'")
    if "dp" not in have and not {"p_A", "p_B"} <= have:
        missing = sorted({"p_A", "p_B"} - have)
        fail("no pressure columns: expected 'dp [bar]' or both 'p_A [bar]' and 'p_B [bar]' "
             f"(missing {', '.join(missing)})")
    if "mode" not in have and meta["mode"] is None:
        fail("no column 'mode' and no '# mode: motor|pump' line")
    if meta["mode"] is not None and meta["mode"] not in MODES:
        fail(f"mode must be motor or pump, got {meta['mode']!r}", None)
    given_eta = [e for e in ETAS if e in have]
    raw_v, raw_hm = {"Q_A", "Q_B"} & have, "M" in have
    if not given_eta and not raw_v and not raw_hm:
        fail("no efficiency data: expected columns eta_v and/or eta_hm, or the raw flows "
             "Q_A, Q_B [L/min] and torque M [N*m]")
    if (raw_v or raw_hm) and meta["V_g_max"] is None and not (
            ("eta_v" in have or not raw_v) and ("eta_hm" in have or not raw_hm)):
        fail("raw flows / torque need the geometric displacement: add a line "
             "'# V_g_max: 61 cm^3' before the header (or pass V_g_max)")


def _metadata(k, v, file, line):
    if METADATA[k] is None:
        v = v.strip()
        if k == "high_port":
            v = v.upper()
            if v not in ("A", "B"):
                raise MeasurementError(f"high_port must be A or B, got {v!r}", file=file,
                                       line=line)
        return v
    try:
        return parse_quantity(v, METADATA[k])
    except HydrospiceError as exc:
        raise MeasurementError(f"metadata {k}: {exc.message}", file=file, line=line) from None


def _row(file, line, cells, cols, units, meta, have):
    """A file row -> (Point, None) or (None, RowError): the fields, then ``validate_row``."""
    if len(cells) > len(cols) and all(c.strip() == "" for c in cells[len(cols):]):
        cells = cells[:len(cols)]
    if len(cells) < len(cols):
        return None, RowError(file, line, cols[len(cells):], f"missing column(s): the row has "
                              f"{len(cells)} fields, the header {len(cols)}")
    if len(cells) > len(cols):
        return None, RowError(file, line, [], f"the row has {len(cells)} fields, the header "
                              f"only {len(cols)}")
    problems: list[tuple[str, str]] = []      # (column, what)
    vals: dict = {}
    for c, u, text in zip(cols, units, cells):
        if c in TEXT_COLUMNS:
            vals[c] = text.strip()
        elif u is not None:
            v, why = cell_value(text, u)
            if why:
                problems.append((c, why))
            else:
                vals[c] = v
    return validate_row(file, line, vals, have, meta, problems)


def validate_row(file, line, vals: dict, have, meta: dict, problems=(), need_eta=True):
    """The rules of one operating point, on its values in SI (``vals``: column -> value;
    ``have``: the columns of the file or frame; ``problems``: those found reading the cells).
    (Point, None), or (None, RowError) with every problem of the row in one message.
    ``need_eta``: a point without any efficiency is an error (files; a frame of operating
    points to evaluate may have none)."""
    problems = list(problems)
    mode, sset = _text_fields(vals, have, meta, problems)
    w, dp, p_A, p_B, high = _pressures_and_speed(vals, have, meta, problems)
    V_frac = vals.get("V_frac", 1.0)
    if "V_frac" in vals and not (0 < V_frac <= 1.2):
        problems.append(("V_frac", f"displacement fraction {V_frac:.6g} outside (0, 1.2] "
                                   "(write 100 % or 1 for full displacement)"))
    if problems:
        return None, _bad(file, line, problems)
    pt = Point(file, line, vals.get("point") or f"line{line}", mode, w, abs(dp), V_frac, p_A,
               p_B, high, set=sset)
    pt.raw = {k: vals[k] for k in RAW if k in vals}
    _efficiencies(pt, vals, meta, problems, need_eta)
    if problems:
        return None, _bad(file, line, problems)
    return pt, None


def _text_fields(vals, have, meta, problems):
    """(mode, set) of a row."""
    mode = vals.get("mode") or meta["mode"]
    if "mode" in have:
        m = (vals.get("mode") or "").lower()
        if m == "":
            problems.append(("mode", "missing value"))
        elif m not in MODES:
            problems.append(("mode", f"unknown mode {vals['mode']!r} (motor or pump)"))
        else:
            mode = m
    sset = None
    if "set" in have and vals.get("set", "") != "":
        sset = vals["set"].lower()
        if sset not in SETS:
            problems.append(("set", f"unknown set {vals['set']!r} ({', '.join(SETS)})"))
    return mode, sset


def _pressures_and_speed(vals, have, meta, problems):
    """(w, dp, p_A, p_B, high port) of a row: dp from the port pressures when both are given
    (a given dp must agree), else the dp column with the metadata's high port and low level."""
    w = vals.get("n")
    if w is not None and w == 0:
        problems.append(("n", "zero speed (efficiencies undefined)"))
    p_A, p_B = vals.get("p_A"), vals.get("p_B")
    dp = vals.get("dp")
    high = None
    if p_A is not None and p_B is not None:
        dpp = abs(p_B - p_A)
        high = "B" if p_B >= p_A else "A"
        if dp is not None and abs(dp - dpp) > 1e-3 * max(dpp, 1e5):
            problems.append(("dp", f"dp {dp / 1e5:.6g} bar disagrees with |p_B - p_A| = "
                                   f"{dpp / 1e5:.6g} bar"))
        dp = dpp
    elif dp is not None:
        if dp < 0:
            problems.append(("dp", f"negative pressure difference {dp / 1e5:.6g} bar "
                                   "(dp is |p_HP - p_LP|)"))
        if meta["high_port"]:
            high = meta["high_port"]
            lo = meta["p_low"]
            if lo is not None:
                p_hi = lo + abs(dp)
                p_A, p_B = (p_hi, lo) if high == "A" else (lo, p_hi)
    if dp is not None and dp == 0:
        problems.append(("dp" if "dp" in have else "p_A, p_B",
                         "zero pressure difference (eta_hm undefined)"))
    return w, dp, p_A, p_B, high


def _efficiencies(pt: Point, vals, meta, problems, need_eta):
    """Given efficiencies, else computed from the raw data (efficiency.py); range checks."""
    raw = pt.raw
    for e in ETAS:
        if e in vals:
            setattr(pt, e, vals[e])
            pt.source[e] = "given"
    V_g = meta["V_g_max"] * pt.V_frac if meta["V_g_max"] is not None else None
    if V_g is not None:
        Q_hp = _q_high(pt, raw)
        if pt.eta_v is None and Q_hp is not None:
            pt.eta_v = float(eff.eta_v(pt.mode, Q_hp, pt.w, V_g))
            pt.source["eta_v"] = "raw"
        if pt.eta_hm is None and "M" in raw:
            pt.eta_hm = float(eff.eta_hm(pt.mode, raw["M"], pt.dp, V_g))
            pt.source["eta_hm"] = "raw"
        if pt.eta_t is None and Q_hp is not None and "M" in raw:
            pt.eta_t = float(eff.eta_t(pt.mode, Q_hp, raw["M"], pt.w, pt.dp))
            pt.source["eta_t"] = "raw"
        if "Q_dr" in raw:
            pt.raw["eta_v_drain"] = float(eff.eta_v_drain(pt.mode, raw["Q_dr"], pt.w, V_g))
    elif ({"Q_A", "Q_B"} & set(raw)) and pt.eta_v is None:
        problems.append(("Q_B", "raw flows but no V_g_max to compute eta_v"))
    for e in ETAS:
        v = getattr(pt, e)
        if v is not None and not (ETA_RANGE[0] < v < ETA_RANGE[1]):
            src = "" if pt.source.get(e) == "given" else " (computed from the raw data)"
            problems.append((e, f"efficiency {v:.6g}{src} outside (0, 1.2)"))
    if need_eta and pt.eta_v is None and pt.eta_hm is None:
        problems.append(("eta_v, eta_hm", "no efficiency for this point (neither given nor "
                                          "computable from the raw data)"))


def _drop_duplicates(points, rejected):
    """Points with equal keys (``Point.key``): the later one of two that agree is excluded;
    two that disagree are both excluded, each message naming the other line."""
    kept, first_of, rejected = [], {}, list(rejected)
    for pt in points:
        k = pt.key()
        if k not in first_of:
            first_of[k] = pt
            kept.append(pt)
            continue
        prev = first_of[k]
        same = all(_close(pt.eta(e), prev.eta(e)) for e in ETAS)
        what = "duplicate" if same else "conflicting duplicate"
        rejected.append(RowError(pt.file, pt.line, list(_KEY_COLUMNS),
                                 f"{what} of the point at line {prev.line} ({pt.label()}); the "
                                 "row is excluded" + ("" if same else
                                                      " (and so is the first one: the two "
                                                      "disagree)")))
        if not same and prev in kept:
            kept.remove(prev)
            rejected.append(RowError(prev.file, prev.line, list(_KEY_COLUMNS),
                                     f"conflicting duplicate of the point at line {pt.line} "
                                     f"({pt.label()}); the row is excluded"))
    rejected.sort(key=lambda e: e.line)
    return kept, rejected


def _close(a, b):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-300)


def _q_high(pt: Point, raw: dict):
    """The flow at the high-pressure port: the one into a motor, out of a pump."""
    port = pt.high_port
    if port is None:
        port = "B" if "Q_B" in raw else "A"
    return raw.get(f"Q_{port}")


def _bad(file, line, problems):
    cols = []
    for c, _ in problems:
        if c not in cols:
            cols.append(c)
    msg = "; ".join(f"{c}: {w}" if len(problems) > 1 else w for c, w in problems)
    return RowError(file, line, cols, msg)


# ============================================================================ writing
def write_measurements(path, points, *, columns=("point", "mode", "n [rpm]", "p_A [bar]",
                                                  "p_B [bar]", "V_frac [%]", "eta_v [1]",
                                                  "eta_hm [1]", "set"),
                       metadata: dict | None = None, comment: str | None = None):
    """Write points (``Point`` objects or dicts of SI values by column name) as a CSV of this
    format. ``columns`` are header cells ``name [unit]``; values are converted from SI."""
    path = Path(path)
    out = [f"# {c}" for c in (comment or "").splitlines()]
    out += [f"# {k}: {v}" for k, v in (metadata or {}).items()]
    out.append(",".join(columns))
    numeric = {k: (si, d) for k, (si, d, _) in COLUMNS.items() if si is not None}
    parsed = header_units(columns, COLUMNS, ALIASES, numeric)
    for p in points:
        row = []
        for name, u in parsed:
            if isinstance(p, Point):
                v = {"n": p.w, "point": p.id}.get(name)
                if v is None:
                    v = getattr(p, name) if hasattr(p, name) else p.raw.get(name)
            else:
                v = p.get(name)
            if v is None:
                row.append("")
            elif isinstance(v, str) or u is None:
                row.append(str(v))
            else:
                row.append(f"{u.from_si(float(v)):.12g}")
        out.append(",".join(row))
    path.write_text("\n".join(out) + "\n")
    return path


# ============================================================================ the SI frame
@dataclass
class Measurements:
    """Operating points in SI: ``mode``, ``n_rpm``, ``w`` (rad/s, signed), ``dp`` (Pa > 0),
    ``p_LP`` (Pa or NaN), ``V_frac``, ``mu`` (Pa s or NaN), ``row`` (file line) and the
    measured channels. ``excluded``: one message per bad row."""
    data: pd.DataFrame
    excluded: list = field(default_factory=list)
    source: str = ""
    units: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    rejected: int = 0

    @property
    def channels(self):
        return [c for c in CHANNELS if c in self.data.columns and self.data[c].notna().any()]

    def __len__(self):
        return len(self.data)


def read_measurements(path, default_mode="motor", V_g_max=None) -> Measurements:
    """Read and validate a measurement CSV (``load_measurements``) as a Measurements frame
    in SI. ``V_g_max`` (m^3/rev): needed when the file gives only raw flows and torque and no
    ``# V_g_max:`` line (``analysis.compare.rig_V_g_max(netlist)``). Bad rows are excluded
    and listed in ``Measurements.excluded``; a file that cannot be used at all raises
    MeasurementError."""
    return measurements_from_set(load_measurements(path, V_g_max=V_g_max, mode=default_mode))


def measurements_from_set(ms: MeasurementSet) -> Measurements:
    """Adapter: a MeasurementSet -> Measurements (SI frame). The speed as written and the
    high-pressure port (``high_port``, when the row gives both port pressures: the rig then
    takes the direction of rotation from it, ``analysis.rig.Rig.direction``); port flows
    Q_A / Q_B become Q_HP / Q_LP."""
    rows = []
    for P in ms.points:
        hp = P.high_port if P.high_port in ("A", "B") else None
        hp_is_B = hp == "B" if hp else (P.mode == "motor") == (P.w >= 0)
        r = {"row": P.line, "point": P.id, "mode": P.mode, "w": P.w, "high_port": hp,
             "n_rpm": P.w * 30 / math.pi, "dp": P.dp,
             "p_LP": P.p_low if P.p_low is not None else np.nan, "V_frac": P.V_frac,
             "mu": np.nan}
        for c in ETAS:
            v = getattr(P, c, None)
            r[c] = np.nan if v is None else float(v)
        raw = P.raw or {}
        qa, qb = raw.get("Q_A"), raw.get("Q_B")
        if qa is not None or qb is not None:
            hp_q, lp_q = (qb, qa) if hp_is_B else (qa, qb)
            r["Q_HP"] = np.nan if hp_q is None else abs(hp_q)
            r["Q_LP"] = np.nan if lp_q is None else abs(lp_q)
        for c in ("Q_dr", "M"):
            if raw.get(c) is not None:
                r[c] = abs(raw[c])
        rows.append(r)
    if not rows:
        raise MeasurementError(f"no usable operating point ({len(ms.rejected)} rows rejected"
                               + (f": {ms.rejected[0]}" if ms.rejected else "") + ")",
                               file=ms.file)
    m = Measurements(pd.DataFrame(rows), [str(e) for e in ms.rejected], ms.file,
                     warnings=list(ms.warnings))
    m.rejected = len(ms.rejected)
    return m


def measurements_from_frame(df: pd.DataFrame, source="<frame>") -> Measurements:
    """Measurements from a DataFrame already in SI (columns as ``Measurements.data``: ``w``
    or ``n_rpm``, ``dp``, optional ``mode`` (default motor), ``V_frac``, ``p_LP``, ``mu``,
    ``point``, ``row`` and measured channels). Every row goes through the file's row rules
    (``validate_row``: speed, pressure difference, displacement, mode, efficiency range;
    duplicates); a bad row is excluded with its message in ``excluded``, NaN is 'not given'
    (the operating point itself must be complete). Efficiencies are optional here."""
    d = df.copy().reset_index(drop=True)
    if "dp" not in d or ("w" not in d and "n_rpm" not in d):
        raise MeasurementError("a frame of operating points needs the columns 'dp' [Pa] and "
                               "'w' [rad/s] or 'n_rpm'", file=source)
    if "w" not in d:
        d["w"] = d["n_rpm"] * math.pi / 30
    if "n_rpm" not in d:
        d["n_rpm"] = d["w"] * 30 / math.pi
    for c, v in (("mode", "motor"), ("V_frac", np.nan), ("mu", np.nan), ("p_LP", np.nan)):
        if c not in d:
            d[c] = v
    if "row" not in d:
        d["row"] = np.arange(len(d)) + 2
    meta = {"V_g_max": None, "mode": "motor", "high_port": None, "p_low": None}
    have = {"n", "dp", "mode", "V_frac"} | ({"point"} & set(d)) | (set(ETAS) & set(d))
    points, rejected, index = [], [], {}
    for i, r in enumerate(d.to_dict("records")):
        vals, problems = _frame_values(r, have)
        pt, err = validate_row(source, int(r["row"]), vals, have, meta, problems,
                               need_eta=False)
        if err is not None:
            rejected.append(err)
        else:
            points.append(pt)
            index[id(pt)] = i
            d.at[i, "mode"] = pt.mode
    points, rejected = _drop_duplicates(points, rejected)
    if not points:
        raise MeasurementError(f"no usable operating point ({len(rejected)} rows rejected"
                               + (f": {rejected[0]}" if rejected else "") + ")", file=source)
    keep = sorted(index[id(p)] for p in points)
    m = Measurements(d.iloc[keep].reset_index(drop=True), [str(e) for e in rejected], source)
    m.rejected = len(rejected)
    return m


def _frame_values(r: dict, have):
    """A frame row -> (SI values by file column, problems); NaN: 'not given'."""
    vals, problems = {}, []
    for c in have:
        x = r.get("w") if c == "n" else r.get(c)
        if c in ("mode", "point"):
            if isinstance(x, str):
                vals[c] = x.strip()
            continue
        try:
            x = float(x)
        except (TypeError, ValueError):
            problems.append((c, f"not a number ({x!r})"))
            continue
        if math.isfinite(x):
            vals[c] = x
        elif c in ("n", "dp"):
            problems.append((c, "missing value" if math.isnan(x) else f"not finite ({x!r})"))
    return vals, problems


def write_frame(meas_or_df, path, header_note: str | None = None, V_g_max=None):
    """Write measurements (a Measurements or an SI frame as ``Measurements.data``) as a CSV
    of the project's format (``write_measurements``): port pressures (when the low level is
    known) or dp, flows at A and B, drain, torque and the efficiencies."""
    df = meas_or_df.data if isinstance(meas_or_df, Measurements) else meas_or_df
    ports = "p_LP" in df and bool(np.isfinite(df["p_LP"].to_numpy(float)).all())
    rows = []
    for i in range(len(df)):
        r = df.iloc[i]
        w = float(r["w"]) if "w" in df else float(r["n_rpm"]) * math.pi / 30
        hp = r.get("high_port")
        hp_is_B = hp == "B" if hp in ("A", "B") else (r["mode"] == "motor") == (w >= 0)
        d = {"point": str(r.get("point", f"p{i + 1}")), "mode": r["mode"], "n": abs(w),
             "V_frac": float(r["V_frac"]) if "V_frac" in df and np.isfinite(r["V_frac"])
             else 1.0}
        if ports:     # port pressures (the low level and the high port are in the file)
            p_lp = float(r["p_LP"])
            p_hp = p_lp + float(r["dp"])
            d.update(p_A=p_lp if hp_is_B else p_hp, p_B=p_hp if hp_is_B else p_lp)
        else:
            d["dp"] = float(r["dp"])
        if "Q_HP" in df:
            qa, qb = (r.get("Q_LP"), r["Q_HP"]) if hp_is_B else (r["Q_HP"], r.get("Q_LP"))
            d["Q_A"], d["Q_B"] = qa, qb
        for c in ("Q_dr", "M") + ETAS:
            if c in df and np.isfinite(r[c]):
                d[c] = float(r[c])
        rows.append(d)
    cols = ["point", "mode", "n [rpm]"] + (["p_A [bar]", "p_B [bar]"] if ports else
                                           ["dp [bar]"]) + ["V_frac [1]"]
    cols += [c for c, k in (("Q_A [L/min]", "Q_A"), ("Q_B [L/min]", "Q_B"),
                            ("Q_dr [L/min]", "Q_dr"), ("M [N*m]", "M"), ("eta_v [1]", "eta_v"),
                            ("eta_hm [1]", "eta_hm"), ("eta_t [1]", "eta_t"))
             if any(k in d for d in rows)]
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    meta = {"V_g_max": f"{V_g_max * 1e6:.6g} cm^3"} if V_g_max else None
    return write_measurements(path, rows, columns=tuple(cols), metadata=meta,
                              comment=header_note)
