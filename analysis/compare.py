"""Compare a rig model with measurements on every measured operating point.

    meas = read_measurements("bench.csv")                 # one row per operating point
    rig = RigModel("rig.yaml")                            # built once; parameters symbolic
    cmp = compare(rig, meas)                              # per-point errors, summaries
    cmp.errors                                            # DataFrame: measured, model, rel. error
    write_compare_report(cmp, "out/compare")              # tables, maps, HTML + JSON

Measurement file (CSV, one row per operating point, units in the header in brackets,
docs/diagnosis.md): ``mode`` (pump | motor), ``n [rpm]`` (signed: direction of rotation),
``dp [bar]`` (or ``p_A``/``p_B`` or ``p_HP``/``p_LP``), optional ``p_LP``, ``V_frac`` (or
``beta [deg]``), ``nu [cSt]`` (or ``mu [Pa*s]``), and any of ``eta_v``, ``eta_hm``, ``eta_t``,
``Q_HP``, ``Q_LP``, ``Q_dr`` (or ``Q_A``, ``Q_B``) ``[L/min]``, ``M [N*m]``. Missing
efficiencies are computed from the raw flows and torque (``library/bentaxis/efficiency.py``,
the one home of the definitions). Bad rows (missing or non-finite values, efficiencies
outside (0, 1.2), duplicated points, unknown modes) are reported and excluded, never used.

The model side is a rig netlist: a unit (sub-netlist with a ``bentaxis.ChamberSet``) between
pressure sources, driven by a ``mechanical.SpeedSource`` (``RigSpec.detect`` finds the pieces;
every name can be overridden). Each point is a periodic steady state (one piston period,
``analysis.periodic.PeriodicRunner``'s compiled integrator) warm-started from the last state
at that point; a parameter that does not enter the differential equations (a friction
torque on a speed-driven shaft) is re-evaluated on the stored trajectory without integrating.
Mean flows are exact differences of the meters' integrals (the high-pressure flow from the
mass balance of the low-pressure and drain meters, exact at periodic steady state and less
sensitive to the integration tolerance than the delivery meter with its compression spikes);
the mean torque is the kinematic torque's integral plus the trapezoidal mean of the (smooth)
rest.
"""
from __future__ import annotations

import base64
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from hydrospice.library.bentaxis import efficiency as eff
from hydrospice.ports.errors import HydrospiceError, SolverError

#: quantities compared, in display order, with their display unit and factor from SI
CHANNELS = {
    "eta_v": ("%", 100.0), "eta_hm": ("%", 100.0), "eta_t": ("%", 100.0),
    "Q_HP": ("L/min", 6e4), "Q_LP": ("L/min", 6e4), "Q_dr": ("L/min", 6e4),
    "M": ("N*m", 1.0),
}
ETAS = ("eta_v", "eta_hm", "eta_t")


# ============================================================================ measurements
#: canonical column -> (aliases, default unit in the file, SI unit)
_COLS = {
    "mode": (("mode", "quadrant"), None, None),
    "n": (("n", "speed", "n_rpm"), "rpm", "rpm"),
    "dp": (("dp", "delta_p", "deltap", "p_diff"), "bar", "Pa"),
    "p_A": (("p_a",), "bar", "Pa"),
    "p_B": (("p_b",), "bar", "Pa"),
    "p_HP": (("p_hp", "p_high"), "bar", "Pa"),
    "p_LP": (("p_lp", "p_low", "p_boost"), "bar", "Pa"),
    "p_case": (("p_case", "p_drain"), "bar", "Pa"),
    "V_frac": (("v_frac", "vfrac", "displacement", "alpha"), "1", "1"),
    "beta": (("beta",), "deg", "rad"),
    "nu": (("nu", "viscosity"), "cSt", "m^2/s"),
    "mu": (("mu",), "Pa*s", "Pa*s"),
    "eta_v": (("eta_v", "etav"), "1", "1"),
    "eta_hm": (("eta_hm", "etahm"), "1", "1"),
    "eta_t": (("eta_t", "etat"), "1", "1"),
    "Q_HP": (("q_hp",), "L/min", "m^3/s"),
    "Q_LP": (("q_lp",), "L/min", "m^3/s"),
    "Q_A": (("q_a",), "L/min", "m^3/s"),
    "Q_B": (("q_b",), "L/min", "m^3/s"),
    "Q_dr": (("q_dr", "q_drain", "q_l", "drain"), "L/min", "m^3/s"),
    "M": (("m", "torque", "t_shaft", "m_shaft"), "N*m", "N*m"),
}
_ALIAS = {a: c for c, (al, _, _) in _COLS.items() for a in al}
_HEADER = re.compile(r"^\s*([^\[\(]+?)\s*(?:[\[\(]\s*(.*?)\s*[\]\)])?\s*$")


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


def _convert(series, unit, si):
    from hydrospice.ports.units import convert
    if unit in (None, "", "1", "-") and si == "1":
        return series.astype(float)
    f = convert(1.0, unit, si) if unit not in ("degC", "degF") else None
    if f is None:
        raise HydrospiceError(f"offset unit {unit!r} not supported here")
    return series.astype(float) * f


def read_measurements(path, default_mode="motor", V_g_max=None) -> Measurements:
    """Read and validate a measurement CSV in the project's format (docs/measurements.md,
    ``hydrospice.calibration.measurements``: the one reader and validator), as a
    Measurements frame in SI. ``V_g_max`` (m^3/rev): needed when the file gives only raw
    flows and torque and no ``# V_g_max:`` line (``rig_V_g_max(netlist)``). Bad rows are
    excluded and listed in ``Measurements.excluded``; a file that cannot be used at all
    raises HydrospiceError."""
    try:
        from hydrospice.calibration.measurements import load_measurements
    except ImportError:     # the calibration package absent: the reader below
        return read_measurements_csv(path, default_mode)
    ms = load_measurements(path, V_g_max=V_g_max, mode=default_mode)
    return measurements_from_set(ms)


def measurements_from_set(ms) -> Measurements:
    """Adapter: a ``calibration.measurements.MeasurementSet`` -> Measurements (SI frame).
    The sign of the speed follows the high-pressure port (motor: B high turns +phi; pump:
    A high), the convention of the rigs."""
    rows = []
    for P in ms.points:
        hp = P.high_port
        if hp in ("A", "B"):
            sign = 1.0 if (P.mode == "motor") == (hp == "B") else -1.0
        else:
            sign = 1.0
        hp_is_B = (P.mode == "motor") == (sign > 0)
        r = {"row": P.line, "point": P.id, "mode": P.mode, "w": abs(P.w) * sign,
             "n_rpm": abs(P.w) * sign * 30 / math.pi, "dp": P.dp,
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
    df = pd.DataFrame(rows)
    excl = [str(e) for e in ms.rejected]
    if df.empty:
        raise HydrospiceError(f"{ms.file}: no usable operating point ({len(ms.rejected)} rows "
                              "rejected" + (f": {ms.rejected[0]}" if ms.rejected else "") + ")")
    m = Measurements(df, excl, ms.file, warnings=list(ms.warnings))
    m.rejected = len(ms.rejected)
    return m


def rig_V_g_max(netlist, overlays=(), overrides=None) -> float:
    """Geometric displacement (m^3/rev) of a rig's unit at its netlist angle, without
    building the model (for measurement files that give raw flows only)."""
    from hydrospice.library.laws import geometric_displacement
    c, _ = load_rig_circuit(netlist, None, overlays, overrides)
    ch = [s.instance for s in c.components.values()
          if s.instance.type_name in ("bentaxis.ChamberSet", "bentaxis.VariableChamberSet")]
    if not ch:
        return None
    v = ch[0].values
    beta = v.get("beta", math.radians(25.0))
    if not isinstance(beta, (int, float)):
        return None
    return float(geometric_displacement(int(v.get("n_p", 7)), v["D_pi"], v["R_A"], beta))


def read_measurements_csv(path, default_mode="motor") -> Measurements:
    """A stand-alone reader of the same kind of file (also Q_HP / Q_LP columns and a
    viscosity column), used when ``hydrospice.calibration`` is not available."""
    path = Path(path)
    try:
        raw = pd.read_csv(path, comment="#", skipinitialspace=True, dtype=str)
    except FileNotFoundError:
        raise HydrospiceError(f"measurement file not found: {path}") from None
    except Exception as e:  # pandas parser errors
        raise HydrospiceError(f"{path}: cannot read as CSV ({type(e).__name__}: {e})") from None
    cols, units = {}, {}
    for h in raw.columns:
        mh = _HEADER.match(str(h))
        name, unit = (mh.group(1), mh.group(2)) if mh else (str(h), None)
        canon = _ALIAS.get(name.strip().lower().replace(" ", "_"))
        if canon is None:
            continue
        if canon in cols:
            raise HydrospiceError(f"{path}: columns {cols[canon]!r} and {h!r} both give {canon}")
        cols[canon] = h
        units[canon] = unit or _COLS[canon][1]
    if "n" not in cols:
        raise HydrospiceError(f"{path}: no speed column (n [rpm]); columns: {list(raw.columns)}")
    have_dp = "dp" in cols or {"p_A", "p_B"} <= set(cols) or {"p_HP", "p_LP"} <= set(cols)
    if not have_dp:
        raise HydrospiceError(f"{path}: no pressure difference (dp [bar], or p_A and p_B, or "
                              "p_HP and p_LP)")
    meas_cols = [c for c in ("eta_v", "eta_hm", "eta_t", "Q_HP", "Q_LP", "Q_A", "Q_B", "Q_dr",
                             "M") if c in cols]
    if not meas_cols:
        raise HydrospiceError(f"{path}: no measured quantity (eta_v, eta_hm, eta_t, Q_HP, Q_LP, "
                              "Q_dr or M)")
    df = pd.DataFrame(index=raw.index)
    try:   # file line of each row (comments and blank lines skipped as pandas does)
        lines = [i + 1 for i, ln in enumerate(path.read_text().splitlines())
                 if ln.strip() and not ln.lstrip().startswith("#")][1:]
    except (OSError, UnicodeDecodeError):
        lines = []
    df["row"] = lines[:len(raw)] if len(lines) >= len(raw) else raw.index + 2
    for c, h in cols.items():
        if c == "mode":
            df["mode"] = raw[h].fillna("").str.strip().str.lower()
            continue
        num = pd.to_numeric(raw[h], errors="coerce")
        try:
            df[c] = _convert(num, units[c], _COLS[c][2])
        except HydrospiceError as e:
            raise HydrospiceError(f"{path}: column {h!r}: {e}") from None
        except Exception as e:
            raise HydrospiceError(f"{path}: column {h!r}: unit {units[c]!r} not readable as "
                                  f"{_COLS[c][1]} ({type(e).__name__})") from None
        df.loc[raw[h].notna() & num.isna(), c + "__bad"] = raw[h]
    if "mode" not in df:
        df["mode"] = default_mode
    df.loc[df["mode"] == "", "mode"] = default_mode
    excluded = []
    keep = np.ones(len(df), bool)

    def drop(i, msg):
        if keep[i]:
            excluded.append(f"{path.name}:{int(df['row'].iat[i])}: {msg}; row excluded")
        keep[i] = False

    for i in range(len(df)):
        r = df.iloc[i]
        for c in cols:
            if c + "__bad" in df and isinstance(r.get(c + "__bad"), str):
                drop(i, f"{c} = {r[c + '__bad']!r} is not a number")
        if r["mode"] not in eff.MODES:
            drop(i, f"mode {r['mode']!r} is not pump or motor")
        if not np.isfinite(r["n"]) or r["n"] == 0:
            drop(i, "speed n missing or zero")
    # pressures
    if "dp" in df:
        dp = df["dp"].abs()
    elif {"p_A", "p_B"} <= set(df):
        dp = (df["p_B"] - df["p_A"]).abs()
    else:
        dp = (df["p_HP"] - df["p_LP"]).abs()
    df["dp"] = dp
    if "p_LP" not in df:
        if {"p_A", "p_B"} <= set(df):
            df["p_LP"] = np.minimum(df["p_A"], df["p_B"])
        elif "p_HP" in df and "dp" in cols:
            df["p_LP"] = df["p_HP"] - df["dp"]
        else:
            df["p_LP"] = np.nan
    for i in range(len(df)):
        if not np.isfinite(df["dp"].iat[i]) or df["dp"].iat[i] <= 0:
            drop(i, "pressure difference missing or not positive")
    df["n_rpm"] = df["n"]
    df["w"] = df["n"] * math.pi / 30
    if "V_frac" not in df:
        df["V_frac"] = np.nan
    if "mu" not in df:
        df["mu"] = np.nan
    # port flows Q_A / Q_B -> Q_HP / Q_LP by mode and direction
    if "Q_A" in df or "Q_B" in df:
        hp_is_B = (df["mode"] == "motor") == (df["w"] > 0)
        for c_hp, c_lp in (("Q_HP", "Q_LP"),):
            qa = df.get("Q_A", pd.Series(np.nan, index=df.index)).abs()
            qb = df.get("Q_B", pd.Series(np.nan, index=df.index)).abs()
            if c_hp not in df:
                df[c_hp] = np.where(hp_is_B, qb, qa)
            if c_lp not in df:
                df[c_lp] = np.where(hp_is_B, qa, qb)
    for c in ("Q_HP", "Q_LP", "Q_dr", "M"):
        if c in df:
            df[c] = df[c].abs()
    for i in range(len(df)):
        for c in ETAS:
            if c in df and np.isfinite(df[c].iat[i]) and not 0 < df[c].iat[i] < 1.2:
                drop(i, f"{c} = {df[c].iat[i]:.4g} outside (0, 1.2)")
        present = [c for c in meas_cols if c in df and np.isfinite(df[c].iat[i])]
        if not present:
            drop(i, "no measured value")
    # duplicates (same operating point)
    key = list(zip(df["mode"], np.round(df["n_rpm"], 3), np.round(df["dp"] / 1e3, 3),
                   np.round(df["V_frac"].fillna(1.0), 5), np.round(df["mu"].fillna(0) * 1e6, 3)))
    seen = {}
    for i, k in enumerate(key):
        if not keep[i]:
            continue
        if k in seen:
            drop(i, f"duplicate of the point in line {seen[k]}")
        else:
            seen[k] = int(df["row"].iat[i])
    out = df[keep].drop(columns=[c for c in df.columns if c.endswith("__bad") or c == "n"])
    out = out.reset_index(drop=True)
    if len(out) == 0:
        raise HydrospiceError(f"{path}: no usable operating point ({len(excluded)} rows excluded"
                              + (f": {excluded[0]}" if excluded else "") + ")")
    return Measurements(out, excluded, str(path), units)


def measurements_from_frame(df: pd.DataFrame, source="<frame>") -> Measurements:
    """Measurements from a DataFrame already in SI (columns as ``Measurements.data``)."""
    d = df.copy().reset_index(drop=True)
    if "w" not in d:
        d["w"] = d["n_rpm"] * math.pi / 30
    if "n_rpm" not in d:
        d["n_rpm"] = d["w"] * 30 / math.pi
    for c, v in (("mode", "motor"), ("V_frac", np.nan), ("mu", np.nan), ("p_LP", np.nan)):
        if c not in d:
            d[c] = v
    if "row" not in d:
        d["row"] = np.arange(len(d)) + 2
    return Measurements(d, [], source)


def write_measurements(meas_or_df, path, header_note: str | None = None, V_g_max=None):
    """Write measurements (an SI frame as ``Measurements.data``) as a CSV of the project's
    format (docs/measurements.md): port pressures, flows at A and B, drain, torque and the
    efficiencies."""
    df = meas_or_df.data if isinstance(meas_or_df, Measurements) else meas_or_df
    ports = "p_LP" in df and bool(np.isfinite(df["p_LP"].to_numpy(float)).all())
    rows = []
    for i in range(len(df)):
        r = df.iloc[i]
        w = float(r["w"]) if "w" in df else float(r["n_rpm"]) * math.pi / 30
        hp_is_B = (r["mode"] == "motor") == (w >= 0)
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
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        from hydrospice.calibration.measurements import write_measurements as _write
    except ImportError:
        _write = None
    meta = {"V_g_max": f"{V_g_max * 1e6:.6g} cm^3"} if V_g_max else None
    if _write is not None:
        return _write(path, rows, columns=tuple(cols), metadata=meta, comment=header_note)
    import csv
    with open(path, "w", newline="") as f:
        for line in (header_note or "").splitlines():
            f.write(f"# {line}\n")
        wr = csv.writer(f)
        wr.writerow(cols)
        for d in rows:
            wr.writerow([d.get(c.split(" ")[0], "") for c in cols])
    return path


# ============================================================================ the rig
@dataclass
class RigSpec:
    """Where the comparison finds things in a rig model (model parameter / output names)."""
    unit: str = "unit"
    speed_param: str = "dyno.w0"
    torque_value: str = "dyno.tau"            # mean torque delivered to the load (value)
    torque_quad: str | None = "unit.chambers.int_M_kin"   # exact part (kinematic torque)
    torque_quad_value: str | None = "unit.chambers.M_kin"
    torque_quad_sign: float = -1.0            # torque_value ~ sign * M_kin
    p_A_param: str = "tank.p"
    p_B_param: str = "supply.p"
    p_A_value: str = "unit.vol_A.p"
    p_B_value: str = "unit.vol_B.p"
    p_case_param: str | None = "case.p"
    mass_A: str = "unit.meter_A.mass"         # mass INTO the unit at A
    mass_B: str = "unit.meter_B.mass"
    mass_case: str = "unit.meter_case.mass"   # mass OUT of the unit's case port
    effect_flows: list = field(default_factory=list)   # [(component, has_case)]
    rho0_param: str = "fluid.rho0"
    mu_param: str | None = "fluid.mu0"
    displacement_params: list = field(default_factory=lambda: ["unit.chambers.beta"])
    p0_params: dict = field(default_factory=dict)      # model param -> 'A' | 'B' | 'HP' | 'LP'
    n_p: int = 7
    geometry: dict = field(default_factory=lambda: {"D_pi": "unit.chambers.D_pi",
                                                     "R_A": "unit.chambers.R_A",
                                                     "beta": "unit.chambers.beta"})
    beta_max: float | None = None
    p_LP_default: float | None = None

    def update(self, overrides: dict | None):
        for k, v in (overrides or {}).items():
            if not hasattr(self, k):
                import difflib
                close = difflib.get_close_matches(k, list(self.__dataclass_fields__), n=3)
                raise HydrospiceError(f"unknown rig setting {k!r}" +
                                      (f"; did you mean {', '.join(close)}?" if close else ""))
            cur = getattr(self, k)
            if isinstance(cur, list) and isinstance(v, str):
                v = [s.strip() for s in v.split(",") if s.strip()]
            elif isinstance(cur, float) and isinstance(v, str):
                v = float(v)
            setattr(self, k, v)
        return self


def _top_nodes(doc: dict) -> list[set]:
    """Connection sets of a netlist's top level (``connections:`` and ``connect:``)."""
    nodes = [set(map(str, c)) for c in (doc.get("connections") or []) if isinstance(c, list)]
    for name, spec in (doc.get("components") or {}).items():
        if isinstance(spec, dict) and isinstance(spec.get("connect"), dict):
            for port, refs in spec["connect"].items():
                refs = refs if isinstance(refs, list) else [refs]
                nodes.append({f"{name}.{port}", *map(str, refs)})
    # merge sets that share a port
    merged = []
    for s in nodes:
        s = set(s)
        for m in [m for m in merged if m & s]:
            s |= m
            merged.remove(m)
        merged.append(s)
    return merged


def detect_rig(doc: dict, circuit, model) -> RigSpec:
    """Find the unit, the speed source, the sources feeding A and B and the meters of a rig
    netlist of the usual layout (see ``netlists/b1_bent_axis_fluid.yaml``)."""
    spec = RigSpec()
    comps = circuit.components
    types = {n: c.instance.type_name for n, c in comps.items()}
    chambers = [n for n, t in types.items() if t in ("bentaxis.ChamberSet",
                                                     "bentaxis.VariableChamberSet")]
    if not chambers:
        raise HydrospiceError("the rig has no bent-axis chamber set (bentaxis.ChamberSet); give "
                              "the rig settings explicitly")
    ch = chambers[0]
    unit = ch.rsplit(".", 1)[0] if "." in ch else ""
    pre = unit + "." if unit else ""
    spec.unit = unit
    inst = comps[ch].instance
    spec.n_p = int(inst.values.get("n_p", 7))
    spec.geometry = {"D_pi": f"{ch}.D_pi", "R_A": f"{ch}.R_A", "beta": f"{ch}.beta"}
    pnames = set(model.param_names)
    spec.displacement_params = [f"{ch}.beta"] if f"{ch}.beta" in pnames else []
    if f"{ch}.beta" in pnames:
        spec.beta_max = float(model.param_values[model.param_index(f"{ch}.beta")])
    spec.torque_quad = f"{ch}.int_M_kin" if f"{ch}.int_M_kin" in model.quad_names else None
    spec.torque_quad_value = f"{ch}.M_kin"
    kin = inst.values.get("kinematic_torque", True)
    if not kin:
        spec.torque_quad = None
    for side in ("A", "B", "case"):
        spec.__setattr__({"A": "mass_A", "B": "mass_B", "case": "mass_case"}[side],
                         f"{pre}meter_{side}.mass")
    spec.p_A_value = f"{pre}vol_A.p"
    spec.p_B_value = f"{pre}vol_B.p"
    spec.p0_params = {k: v for k, v in ((f"{pre}vol_A.p0", "A"), (f"{pre}vol_B.p0", "B"),
                                        (f"{ch}.p0", "HP")) if k in pnames}
    nodes = _top_nodes(doc)

    def node_of(ref):
        for s in nodes:
            if ref in s:
                return s
        return set()

    # the speed source on the shaft node
    for ref in node_of(f"{unit}.shaft"):
        c = ref.split(".")[0]
        if types.get(c) == "mechanical.SpeedSource":
            spec.speed_param, spec.torque_value = f"{c}.w0", f"{c}.tau"
            break
    else:
        srcs = [n for n, t in types.items() if t == "mechanical.SpeedSource"]
        if len(srcs) == 1:
            spec.speed_param, spec.torque_value = f"{srcs[0]}.w0", f"{srcs[0]}.tau"
        else:
            raise HydrospiceError("no mechanical.SpeedSource found on the unit's shaft node")

    # the pressure sources behind A, B and case: walk through two-port elements
    def source_behind(port):
        seen, frontier = {unit}, [node_of(f"{unit}.{port}")]
        while frontier:
            node = frontier.pop()
            for ref in node:
                c = ref.split(".")[0]
                if c in seen:
                    continue
                seen.add(c)
                t = types.get(c, "")
                if t in ("hydraulic.PressureSource", "hydraulic.Tank"):
                    return c
                ps = comps[c].instance.ports() if c in comps else {}
                if set(ps) == {"a", "b"}:
                    other = "b" if ref.endswith(".a") else "a"
                    frontier.append(node_of(f"{c}.{other}"))
        return None

    for side, attr in (("A", "p_A_param"), ("B", "p_B_param"), ("case", "p_case_param")):
        s = source_behind(side)
        if s and f"{s}.p" in pnames:
            setattr(spec, attr, f"{s}.p")
        elif side != "case":
            raise HydrospiceError(f"no pressure source found behind {unit}.{side}")
        else:
            spec.p_case_param = None
    spec.p_LP_default = min(float(model.param_values[model.param_index(spec.p_A_param)]),
                            float(model.param_values[model.param_index(spec.p_B_param)]))
    spec.mu_param = "fluid.mu0" if "fluid.mu0" in pnames else None
    # flow effects (library/effects) on the unit's ports: their flows count as the unit's
    for n in comps:
        q = f"{n}.mass_A"
        if q in model.quad_names and "." not in n:
            spec.effect_flows.append((n, f"{n}.mass_case" in model.quad_names))
    return spec


def _load_yaml(path: Path) -> dict:
    import yaml
    try:
        return yaml.safe_load(path.read_text()) or {}
    except FileNotFoundError:
        raise HydrospiceError(f"netlist not found: {path}") from None


def load_rig_circuit(path, extra: dict | None = None, overlays=(), overrides=None):
    """The rig's circuit with ``extra`` components ({name: netlist component mapping, with
    ``connect:``}) added at the top level, exactly as if their lines were in the file.
    Returns (circuit, doc)."""
    from hydrospice.solver.netlist import load_netlist, load_netlist_text
    import yaml
    path = Path(path)
    doc = _load_yaml(path)
    if not extra:
        return load_netlist(path, overlays=overlays, overrides=overrides), doc
    doc = dict(doc)
    comps = dict(doc.get("components") or {})
    for name, spec in extra.items():
        if name in comps:
            raise HydrospiceError(f"{path}: the rig already has a component {name!r}")
        comps[name] = spec
    doc["components"] = comps
    text = yaml.safe_dump(doc, sort_keys=False)
    return load_netlist_text(text, file=str(path), overlays=overlays, overrides=overrides), doc


# ============================================================================ evaluation
@dataclass
class _PointState:
    xs: np.ndarray
    zs: np.ndarray
    t_end: float
    start: tuple | None = None          # (xs, zs, t) the last f-evaluation started from
    periods: int = 0
    p: np.ndarray | None = None         # parameters of the stored trajectory
    traj: tuple | None = None           # (t, X, Z) of its last period
    qavg: dict | None = None


class RigModel:
    """A rig netlist built once (with optional extra effect components), evaluated at
    operating points for any parameter values (``evaluate``)."""

    def __init__(self, netlist, *, extra: dict | None = None, overlays=(), overrides=None,
                 rig: dict | None = None, n_per_period: int = 24, settings: dict | None = None,
                 tol: float = 1e-4):
        from hydrospice.analysis.periodic import PeriodicRunner
        from hydrospice.solver import build
        import casadi as ca
        self.path = Path(netlist)
        self.extra = dict(extra or {})
        self.overlays, self.overrides, self.rig_overrides = list(overlays or []), \
            dict(overrides or {}), dict(rig or {})
        self.circuit, self.doc = load_rig_circuit(self.path, self.extra, self.overlays,
                                                  self.overrides)
        self.model = build(self.circuit)
        self.spec = detect_rig(self.doc, self.circuit, self.model).update(rig)
        s = {"rtol": float(self.circuit.simulation.get("rtol", 1e-6)),
             "atol": float(self.circuit.simulation.get("atol", 1e-6))}
        s.update(settings or {})
        self.settings = s
        self.tol = tol
        self.runner = PeriodicRunner(self.model, n_per_period=n_per_period, settings=s)
        m = self.model
        # which parameters enter the differential-algebraic equations (the rest only change
        # outputs: re-evaluated on the stored trajectory)
        f = ca.vertcat(m.ode, m.alg)
        self.state_params = set(ca.jacobian(f, m.p).sparsity().get_col()) if f.numel() else set()
        self._qnames = self._quads()
        qidx = [m.quad_names.index(q) for q in self._qnames]
        if qidx:
            qj = ca.jacobian(m.quad[qidx], m.p).sparsity()
            self.quad_params = set(qj.get_col())
        else:
            self.quad_params = set()
        self._vidx = {v: m.value_names.index(v) for v in self._values()}
        self.cache: dict = {}
        self.dp_corr: dict = {}          # point key -> correction of the HP source (Pa)
        self.correct_dp = True
        self.stats = {"full": 0, "fast": 0, "periods": 0}

    # ------------------------------------------------------------------ names
    def _quads(self):
        sp = self.spec
        q = [sp.mass_A, sp.mass_B, sp.mass_case]
        for c, has_case in sp.effect_flows:
            q += [f"{c}.mass_A", f"{c}.mass_B"] + ([f"{c}.mass_case"] if has_case else [])
        if sp.torque_quad:
            q.append(sp.torque_quad)
        for n in q:
            if n not in self.model.quad_names:
                raise HydrospiceError(f"rig output {n!r} is not an integral of the model "
                                      "(set it with the rig settings)")
        return q

    def _values(self):
        sp = self.spec
        v = [sp.torque_value, sp.p_A_value, sp.p_B_value]
        if sp.torque_quad:
            v.append(sp.torque_quad_value)
        for n in v:
            if n not in self.model.value_names:
                raise HydrospiceError(f"rig output {n!r} is not a variable of the model")
        return v

    def param(self, name):
        return float(self.model.param_values[self.model.param_index(name)])

    def V_g(self, beta=None, p=None):
        """Geometric displacement (m^3/rev) from the chamber set's parameters."""
        from hydrospice.library.laws import geometric_displacement
        g = self.spec.geometry
        val = (lambda n: float(p[self.model.param_index(n)])) if p is not None else self.param
        b = val(g["beta"]) if beta is None else beta
        return float(geometric_displacement(self.spec.n_p, val(g["D_pi"]), val(g["R_A"]), b))

    # ------------------------------------------------------------------ points
    def _hp_param(self, pt):
        hp_is_B = (pt.get("mode", "motor") == "motor") == (float(pt["w"]) >= 0)
        return self.spec.p_B_param if hp_is_B else self.spec.p_A_param

    def point_overrides(self, pt, corr=0.0) -> dict:
        """Model parameters that set one operating point (speed, pressures, displacement,
        viscosity, start pressures). ``corr``: added to the high-pressure source so that the
        port pressure difference is the measured one (line losses of the rig)."""
        sp = self.spec
        w = float(pt["w"])
        mode = pt.get("mode", "motor")
        dp = abs(float(pt["dp"])) + float(corr)
        p_lp = pt.get("p_LP", np.nan)
        p_lp = float(p_lp) if p_lp is not None and np.isfinite(p_lp) else sp.p_LP_default
        hp_is_B = (mode == "motor") == (w >= 0)
        p_A, p_B = (p_lp, p_lp + dp) if hp_is_B else (p_lp + dp, p_lp)
        o = {sp.speed_param: w, sp.p_A_param: p_A, sp.p_B_param: p_B}
        for k, side in sp.p0_params.items():
            o[k] = {"A": p_A, "B": p_B, "HP": max(p_A, p_B), "LP": min(p_A, p_B)}[side]
        vf = pt.get("V_frac", np.nan)
        if vf is not None and np.isfinite(vf) and sp.beta_max is not None:
            beta = math.asin(min(1.0, float(vf) * math.sin(sp.beta_max)))
            for k in sp.displacement_params:
                o[k] = beta
        mu = pt.get("mu", np.nan)
        if mu is not None and np.isfinite(mu) and sp.mu_param:
            o[sp.mu_param] = float(mu)
        pc = pt.get("p_case", np.nan)
        if pc is not None and np.isfinite(pc) and sp.p_case_param:
            o[sp.p_case_param] = float(pc)
        return o

    def pvec(self, pt, params: dict | None = None, key=None) -> np.ndarray:
        p = self.model.params(params)
        corr = self.dp_corr.get(key, 0.0) if key is not None else 0.0
        for k, v in self.point_overrides(pt, corr).items():
            p[self.model.param_index(k)] = v
        return p

    def _period(self, pt):
        return 2 * math.pi / (self.spec.n_p * abs(float(pt["w"])))

    def _averages(self, t, Q, V, T):
        m = self.model
        q = {n: float(Q[m.quad_names.index(n), -1] - Q[m.quad_names.index(n), 0]) / T
             for n in self._qnames}
        v = self._value_avgs(t, V, T)
        return q, v

    def _value_avgs(self, t, V, T):
        return {n: float(np.trapezoid(V[i], t) / T) for n, i in self._vidx.items()}

    def _run_periods(self, pt, p, start, fixed=None, cold=False, key=None):
        """Periods from ``start`` until the mean flows and torque change by less than
        ``tol`` (relative) between two periods and the port pressure difference is the
        measured one to ``tol`` (the high-pressure source is corrected between periods), or
        exactly ``fixed`` periods (no correction)."""
        T = self._period(pt)
        p = p.copy()
        i_hp = self.model.param_index(self._hp_param(pt))
        dp_target = abs(float(pt["dp"]))
        xs, zs, t_a = start
        prev = None
        k = 0
        max_p = 80 if cold else 40
        min_p = 3 if cold else 2
        converged = False
        while True:
            k += 1
            t, X, Z, Q, V = self.runner.one_period(t_a, T, xs, zs, p)
            qa, va = self._averages(t, Q, V, T)
            xs, zs = X[:, -1], (Z[:, -1] if Z.size else zs)
            t_a += T
            o = self.outputs(pt, {**qa, **va}, p)
            cur = np.array([o["Q_HP"], o["Q_LP"], o["M"], o["Q_dr"]])
            if fixed is not None:
                if k >= fixed:
                    converged = True
                    break
            else:
                err = dp_target - o["dp_model"]
                dp_ok = abs(err) <= self.tol * dp_target
                if not dp_ok and self.correct_dp:
                    p[i_hp] += err
                    if key is not None:
                        self.dp_corr[key] = self.dp_corr.get(key, 0.0) + err
                if prev is not None and k >= min_p and (dp_ok or not self.correct_dp):
                    scale = np.array([cur[0], cur[0], cur[2],
                                      max(abs(cur[3]), 1e-3 * abs(cur[0]))])
                    if np.all(np.abs(cur - prev) <= self.tol * np.abs(scale) + 1e-300):
                        converged = True
                        break
            if k >= max_p:
                break
            prev = cur
        self.stats["periods"] += k
        return dict(xs=xs, zs=zs, t_end=t_a, traj=(t, X, Z), qavg=qa, vavg=va, periods=k,
                    converged=converged, T=T, p=p)

    def _cold_start(self, p):
        m = self.model
        xs = np.array(m.x0(p)).ravel()
        zs = np.array(m.z0(p)).ravel() if not m.is_ode else np.zeros(0)
        return xs, zs, 0.0

    def _names(self):
        """Per state and per algebraic unknown: the set of variable names it stands for
        (its own and those of its aliases, coefficient +1)."""
        st = self.model.structure
        tab = st.table
        al = {}
        for v, (c, r, k) in (st.alias or {}).items():
            if r is not None and c == 1 and k == 0:
                al.setdefault(r, set()).add(tab.vars[v].name)

        def names(v):
            return frozenset({tab.vars[v].name} | al.get(v, set()))
        return [names(v) for v in self.model.x], [names(v) for v in self.model.z]

    def _dae_fn(self):
        import casadi as ca
        m = self.model
        if not hasattr(self, "_dae"):
            self._dae = ca.Function("dae", [m.t, m.xs, m.zs, m.p], [ca.vertcat(m.ode, m.alg)])
        return self._dae

    def warm_from(self, other: "RigModel"):
        """Start every point from another rig model's states (matched by state name). Where
        both models have the same states and the same equations at the stored trajectory
        (an added torque loss on a speed-driven shaft, for example), the trajectory itself is
        shared, so that the new parameters are evaluated without integrating."""
        (mx, mz), (ox, oz) = self._names(), other._names()

        def match(mine, theirs):
            idx = []
            for a in mine:
                hits = [j for j, b in enumerate(theirs) if a & b]
                if len(hits) != 1:
                    return None
                idx.append(hits[0])
            return np.array(idx, int)
        xi = match(mx, ox)
        if xi is None:
            return
        zi = match(mz, oz) if mz else np.zeros(0, int)
        same_z = zi is not None
        zi = zi if zi is not None else np.zeros(0, int)
        # scaled states: x = xs * nominal
        xf = other.model.x_nom[xi] / self.model.x_nom if len(xi) else np.ones(0)
        zf = (other.model.z_nom[zi] / self.model.z_nom) if len(zi) else np.ones(0)
        oidx = {n: i for i, n in enumerate(other.model.param_names)}
        pmap = np.array([oidx.get(n, -1) for n in self.model.param_names])
        share_ok = same_z and len(mx) == len(ox) and len(mz) == len(oz) and \
            set(self._qnames) <= set(other._qnames) and \
            all(v in other._vidx for v in self._vidx if v != self.spec.torque_value)
        self.dp_corr.update(other.dp_corr)
        for key, st in other.cache.items():
            xs = np.asarray(st.xs)[xi] * xf
            zs = np.asarray(st.zs)[zi] * zf if same_z and len(zi) else np.zeros(len(mz))
            new = _PointState(xs, zs, st.t_end)
            if share_ok and st.traj is not None and st.p is not None:
                p_new = np.where(pmap >= 0, st.p[np.maximum(pmap, 0)], np.nan)
                p_chk = np.where(np.isnan(p_new), self.model.param_values, p_new)
                t, X, Z = st.traj
                Xn = X[xi] * xf[:, None]
                Zn = Z[zi] * zf[:, None] if len(zi) else np.zeros((0, X.shape[1]))
                f_me, f_ot = self._dae_fn(), other._dae_fn()
                same = True
                for j in (0, X.shape[1] // 2, X.shape[1] - 1):
                    a = np.array(f_me(t[j], Xn[:, j], Zn[:, j], p_chk)).ravel()
                    b = np.array(f_ot(t[j], X[:, j], Z[:, j] if Z.size else Z[:, :0].ravel(),
                                      st.p)).ravel()
                    # ode in scaled states: d(xs)/dt = dx/dt / nominal
                    bm = np.concatenate([b[:len(ox)][xi] * xf, b[len(ox):]]) if len(b) else b
                    if a.shape != bm.shape or not np.allclose(a, bm, rtol=1e-10, atol=1e-12):
                        same = False
                        break
                if same:
                    new.p, new.traj = p_new, (t, Xn, Zn)
                    new.qavg = {q: st.qavg[q] for q in self._qnames}
                    new.start, new.periods = (xs, zs, st.t_end), st.periods
            self.cache[key] = new

    def evaluate_point(self, key, pt, p, jac=False):
        """Mean outputs of one point for the parameter vector p. ``jac``: a perturbation of
        the last evaluation (same start state and number of periods, cache unchanged)."""
        st = self.cache.get(key)
        if st is not None and st.p is not None and st.traj is not None:
            diff = set(np.nonzero(p != st.p)[0])
            if not (diff & self.state_params) and not (diff & self.quad_params):
                t, X, Z = st.traj
                V = np.array(self.runner.values_map(t, X, Z, np.repeat(p[:, None], len(t), 1)))
                T = self._period(pt)
                self.stats["fast"] += 1
                out = {**st.qavg, **self._value_avgs(t, V, T)}
                return out, True, st.periods, True
        self.stats["full"] += 1
        if st is None:
            start, cold, fixed = self._cold_start(p), True, None
        elif jac and st.start is not None:
            start, cold, fixed = st.start, False, st.periods
        else:
            start, cold, fixed = (st.xs, st.zs, st.t_end), False, None
        r = self._run_periods(pt, p, start, fixed=fixed, cold=cold, key=None if jac else key)
        if not jac:
            # the trajectory belongs to the last period's parameters (corrected pressure)
            self.cache[key] = _PointState(r["xs"], r["zs"], r["t_end"], start, r["periods"],
                                          r["p"].copy(), r["traj"], r["qavg"])
        return {**r["qavg"], **r["vavg"]}, r["converged"], r["periods"], False

    def outputs(self, pt, avg, p) -> dict:
        """Flows, torque, dp and efficiencies of one point from its mean outputs."""
        sp = self.spec
        rho0 = float(p[self.model.param_index(sp.rho0_param)])
        mA, mB, mc = avg[sp.mass_A], avg[sp.mass_B], avg[sp.mass_case]
        for c, has_case in sp.effect_flows:
            mA += avg[f"{c}.mass_A"]
            mB += avg[f"{c}.mass_B"]
            if has_case:
                mc += avg[f"{c}.mass_case"]
        w = float(pt["w"])
        mode = pt.get("mode", "motor")
        hp_is_B = (mode == "motor") == (w >= 0)
        Q_in_A, Q_in_B, Q_dr = mA / rho0, mB / rho0, mc / rho0
        Q_HP_meter, Q_LP = (abs(Q_in_B), abs(Q_in_A)) if hp_is_B else (abs(Q_in_A), abs(Q_in_B))
        # at periodic steady state the unit stores no mass: HP = LP + drain (motor) or
        # LP - drain (pump). The LP and drain meters are smooth; the HP meter integrates the
        # compression spikes of the delivery and is the most sensitive to the tolerance.
        Q_HP = Q_LP + abs(Q_dr) if mode == "motor" else Q_LP - abs(Q_dr)
        tau = avg[sp.torque_value]
        if sp.torque_quad:
            s = sp.torque_quad_sign
            tau = tau - s * avg[sp.torque_quad_value] + s * avg[sp.torque_quad]
        M = abs(tau)
        dp_m = abs(avg[sp.p_B_value] - avg[sp.p_A_value])
        beta = float(p[self.model.param_index(sp.geometry["beta"])])
        V_g = self.V_g(beta=beta, p=p)
        e = eff.efficiencies(mode, Q_HP, M, w, dp_m, V_g, Q_dr=Q_dr)
        return {"Q_HP": Q_HP, "Q_LP": Q_LP, "Q_dr": abs(Q_dr), "M": M, "dp_model": dp_m,
                "Q_HP_meter": Q_HP_meter,
                "V_g": V_g, **{k: float(v) for k, v in e.items()}}

    def evaluate(self, points: pd.DataFrame, params: dict | None = None, *, jac=False,
                 keys=None, progress=None) -> pd.DataFrame:
        """Model outputs at every point (rows of ``points``: w, dp, mode, p_LP, V_frac, mu)
        for the parameter values ``params`` ({model parameter: SI value})."""
        rows = []
        keys = list(range(len(points))) if keys is None else list(keys)
        for k, (_, pt) in zip(keys, points.iterrows()):
            p = self.pvec(pt, params, key=k)
            try:
                avg, conv, periods, fast = self.evaluate_point(k, pt, p, jac=jac)
                out = self.outputs(pt, avg, p)
                out.update(converged=conv, periods=periods, fast=fast, failed=False)
            except SolverError as e:
                out = {c: np.nan for c in CHANNELS}
                out.update(converged=False, periods=0, fast=False, failed=True, error=str(e))
                self.cache.pop(k, None)
            rows.append(out)
            if progress:
                progress()
        return pd.DataFrame(rows, index=points.index)

    def correct_pressures(self, points: pd.DataFrame, params=None, iterations=1):
        """Evaluate once, so that every point's high-pressure source is corrected to the
        measured port pressure difference (done in every full evaluation anyway); returns
        the points with the corrections as the column ``dp_corr`` (for information)."""
        self.evaluate(points, params)
        pts = points.copy()
        pts["dp_corr"] = [self.dp_corr.get(k, 0.0) for k in range(len(pts))]
        return pts


def evaluate_points(model_or_netlist, points, params: dict | None = None, **kw) -> pd.DataFrame:
    """Model outputs (flows, torque, efficiencies) at the operating points ``points``
    (a Measurements or a DataFrame with w or n_rpm, dp, mode, ...): the thin entry point that
    other analyses call (it uses PeriodicRunner directly; ``analysis.maps`` may replace it)."""
    rig = model_or_netlist if isinstance(model_or_netlist, RigModel) else RigModel(
        model_or_netlist, **kw)
    pts = points.data if isinstance(points, Measurements) else measurements_from_frame(
        points).data
    return rig.evaluate(pts, params)


def synthetic_measurements(rig: RigModel, points, params: dict | None = None, noise=0.002,
                           seed=None, extra_error=None) -> Measurements:
    """'Measurements' made by a rig model: its flows and torque at ``points`` (a DataFrame as
    ``Measurements.data``) with relative Gaussian noise ``noise`` on Q_HP, Q_LP, Q_dr and M;
    the efficiencies are computed from the noisy values (as a test bench does).
    ``extra_error(points, frame)``: an optional distortion applied before the noise."""
    pts = points.data if isinstance(points, Measurements) else \
        measurements_from_frame(points).data
    pts = rig.correct_pressures(pts, params)
    res = rig.evaluate(pts, params)
    if res["failed"].any():
        raise SolverError("synthetic measurements: some points failed")
    rng = np.random.default_rng(seed)
    out = pts.drop(columns=["dp_corr"]).copy()
    out["p_LP"] = out["p_LP"].fillna(rig.spec.p_LP_default)   # the level the data were made at
    for c in ("Q_HP", "Q_LP", "Q_dr", "M"):
        out[c] = res[c].to_numpy()
    if extra_error is not None:
        extra_error(out, res)
    for c in ("Q_HP", "Q_LP", "Q_dr", "M"):
        out[c] = out[c] * (1 + noise * rng.standard_normal(len(out)))
    mode, w, dp, V_g = out["mode"].to_numpy(), out["w"].to_numpy(), out["dp"].to_numpy(), \
        res["V_g"].to_numpy()
    out["eta_v"] = [float(eff.eta_v(mode[i], out["Q_HP"].iat[i], w[i], V_g[i]))
                    for i in range(len(out))]
    out["eta_hm"] = [float(eff.eta_hm(mode[i], out["M"].iat[i], dp[i], V_g[i]))
                     for i in range(len(out))]
    out["eta_t"] = [float(eff.eta_t(mode[i], out["Q_HP"].iat[i], out["M"].iat[i], w[i], dp[i]))
                    for i in range(len(out))]
    return Measurements(out.reset_index(drop=True), [], "synthetic")


# ============================================================================ comparison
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


def _f(x):
    x = float(x)
    return x if np.isfinite(x) else None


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


def compare(rig: RigModel, meas: Measurements, params: dict | None = None, *,
            threshold: float = 0.01, label: str = "model", points=None) -> Comparison:
    """Evaluate ``rig`` at every measured point and compare (relative errors)."""
    pts = meas.data if points is None else points
    res = rig.evaluate(pts, params)
    V_g = res["V_g"].to_numpy()
    mc = measured_channels(meas, V_g)
    chans = [c for c in CHANNELS if c in mc and mc[c].notna().any()]
    err = pd.DataFrame({c: res[c] / mc[c] - 1 for c in chans}, index=pts.index)
    return Comparison(pts, res, mc, err, chans, threshold, label, dict(params or {}))


# ============================================================================ plots
def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _groups(points: pd.DataFrame):
    """(label, mask) per displacement and mode."""
    vf = points["V_frac"].fillna(1.0).round(4)
    out = []
    for mode in sorted(points["mode"].unique()):
        for v in sorted(vf.unique()):
            mask = (points["mode"] == mode) & (vf == v)
            if mask.any():
                out.append((f"{mode}, V/Vmax = {v:g}", mask.to_numpy()))
    return out


def _save(fig, out: Path, stem: str) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for ext in ("png", "svg"):
        f = out / f"{stem}.{ext}"
        fig.savefig(f, dpi=110, bbox_inches="tight")
        files.append(f)
    _plt().close(fig)
    return files


def plot_error_maps(cmps, out, stem="error_maps", channels=None) -> list[Path]:
    """Relative-error maps over (n, dp), one row per channel, one column per displacement /
    mode and comparison (``cmps``: one Comparison or a list: side by side, same colour
    scale). Filled contours where the points span a grid, annotated markers always."""
    plt = _plt()
    cmps = cmps if isinstance(cmps, (list, tuple)) else [cmps]
    channels = channels or [c for c in ("eta_v", "eta_hm", "eta_t") if c in cmps[0].channels] \
        or cmps[0].channels
    groups = _groups(cmps[0].points)
    ncol = len(groups) * len(cmps)
    fig, axes = plt.subplots(len(channels), ncol, figsize=(4.4 * ncol + 1.2, 3.9 * len(channels)),
                             squeeze=False, constrained_layout=True)
    for r, ch in enumerate(channels):
        vmax = max(float(np.nanmax(np.abs(c.errors[ch]))) for c in cmps if ch in c.errors) * 100
        vmax = max(vmax, 1e-3)
        for gi, (glabel, mask) in enumerate(groups):
            for ci, c in enumerate(cmps):
                ax = axes[r, gi * len(cmps) + ci]
                if ch not in c.errors:
                    ax.set_visible(False)
                    continue
                n = c.points["n_rpm"].to_numpy()[mask]
                dp = c.points["dp"].to_numpy()[mask] / 1e5
                e = c.errors[ch].to_numpy()[mask] * 100
                ok = np.isfinite(e)
                if ok.sum() >= 6 and len(np.unique(n[ok])) >= 3 and len(np.unique(dp[ok])) >= 3:
                    try:
                        ax.tricontourf(n[ok], dp[ok], e[ok], levels=np.linspace(-vmax, vmax, 21),
                                       cmap="RdBu_r", alpha=0.8)
                    except Exception:  # degenerate triangulation: markers only
                        pass
                sc = ax.scatter(n, dp, c=e, cmap="RdBu_r", vmin=-vmax, vmax=vmax,
                                edgecolors="k", s=60, zorder=3, clip_on=False)
                ax.margins(0.08)
                top = np.nanmax(dp) if len(dp) else 0
                for x, y, v in zip(n, dp, e):
                    ax.annotate(f"{v:+.2f}", (x, y), textcoords="offset points",
                                xytext=(0, -13 if y >= top else 7), ha="center", fontsize=7)
                ax.set_title(f"{ch} error [%], {c.label}\n{glabel}", fontsize=9)
                ax.set_xlabel("n [rpm]")
                ax.set_ylabel("dp [bar]")
        fig.colorbar(sc, ax=list(axes[r]), shrink=0.9, label=f"{ch} error [%]")
    return _save(fig, Path(out), stem)


def plot_residuals(cmps, out, stem="residuals", channels=None, noise=None) -> list[Path]:
    """Relative error against speed and against pressure, one row per channel; several
    comparisons (before / after) overlaid; ``noise`` ({channel: sigma}) shades +- sigma."""
    plt = _plt()
    cmps = cmps if isinstance(cmps, (list, tuple)) else [cmps]
    channels = channels or [c for c in ("eta_v", "eta_hm", "Q_dr") if c in cmps[0].channels]
    fig, axes = plt.subplots(len(channels), 2, figsize=(10, 3.0 * len(channels)), squeeze=False)
    markers = "osD^v"
    for r, ch in enumerate(channels):
        for ci, c in enumerate(cmps):
            if ch not in c.errors:
                continue
            e = c.errors[ch] * 100
            for k, (x, lab) in enumerate(((c.points["n_rpm"], "n [rpm]"),
                                          (c.points["dp"] / 1e5, "dp [bar]"))):
                ax = axes[r, k]
                ax.scatter(x, e, marker=markers[ci % 5], label=c.label, alpha=0.8)
                ax.axhline(0, color="0.5", lw=0.8)
                if noise and ch in noise and ci == 0:
                    ax.axhspan(-noise[ch] * 100, noise[ch] * 100, color="0.9", zorder=0,
                               label="noise" if k == 0 else None)
                ax.set_xlabel(lab)
                ax.set_ylabel(f"{ch} error [%]")
        axes[r, 0].legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, Path(out), stem)


# ============================================================================ reports
def _img(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode()


def html_page(title: str, sections: list) -> str:
    """A self-contained HTML page: sections of (heading, html or DataFrame or image path)."""
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{title}</title>",
             "<style>body{font-family:sans-serif;max-width:1400px;margin:2em auto;} "
             "table{border-collapse:collapse;font-size:12px} td,th{border:1px solid #ccc;"
             "padding:2px 6px;text-align:right} img{max-width:100%} .verdict{font-size:1.2em;"
             "padding:.5em;background:#f3f3f3;border-left:4px solid #36c}</style></head><body>",
             f"<h1>{title}</h1>"]
    for head, body in sections:
        if head:
            parts.append(f"<h2>{head}</h2>")
        items = body if isinstance(body, list) else [body]
        for b in items:
            if isinstance(b, pd.DataFrame):
                parts.append(b.to_html(float_format=lambda x: f"{x:.4g}", na_rep="", index=False))
            elif isinstance(b, Path) and b.suffix == ".png":
                parts.append(f"<img src='{_img(b)}'>")
            else:
                parts.append(str(b))
    parts.append("</body></html>")
    return "\n".join(parts)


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
        from hydrospice.analysis.series import plot_series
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


def _slug(s):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(s)).strip("_") or "model"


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
