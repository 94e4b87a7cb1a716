"""Outputs of a calibration run (folder ``out``):

* ``calibrated.yaml`` - the second level's parameter set as a netlist overlay
  (``hydrospice run RIG.yaml --params calibrated.yaml``); first level: ``lookup.csv`` (the
  lookup table, ``lookup.LookupTable``) and ``overlays/POINT.yaml`` per calibration point;
* ``errors.csv`` - one row per point (calibration and validation): measured and simulated
  (confirmed: full simulation) efficiencies and their relative errors in %;
* ``error_tables.md`` - the seed's Tables 3-4: relative errors (%) at the calibration
  points, speed x pressure difference, one table per displacement and efficiency;
* ``error_map_<eta>_V<pct>.png`` - relative-error maps over the validation points like
  Fig. 17-18, the calibration area outlined (dashed);
* ``convergence.png`` - best objective per generation of every GA;
* ``summary.json`` - everything above for scripts: parameters with their spread and
  identifiability, objective values (GA, refinement, confirmation), per-point errors,
  evaluation statistics (simulations, fast-path evaluations), notes.
"""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .evaluate import relative_errors


def _f(x):
    if x is None:
        return None
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _display(ps, v):
    return ps.to_display(v) if v is not None else None


def point_records(result):
    recs = []
    for k, p in enumerate(result.points):
        role = ("both" if k in result.cal and k in result.val else
                "calibration" if k in result.cal else "validation")
        r = result.confirmed.get(k, {})
        errs = relative_errors(r, p) if r else {"eta_v": None, "eta_hm": None}
        rec = {"point": p.id, "line": p.line, "set": role, "n_rpm": abs(p.n_rpm),
               "dp_bar": p.dp / 1e5, "V_frac": p.V_frac}
        for e in ("eta_v", "eta_hm"):
            rec[f"{e}_exp"] = _f(getattr(p, e))
            rec[f"{e}_sim"] = _f(r.get(e))
            rec[f"err_{e}_pct"] = None if errs.get(e) is None else 100 * errs[e]
        rec["converged"] = r.get("converged")
        rec["periods"] = r.get("periods")
        rec["solver"] = r.get("solver")       # idas, or ode alone + newton where IDAS failed
        recs.append(rec)
    return recs


def write_reports(result):
    out = Path(result.out)
    files = {}
    params = result.parameters
    # ---------------------------------------------------------------- parameters
    if result.level == "second":
        th = result.theta(0)
        lines = [f"# calibrated parameters: {result.problem.name} (second level, "
                 f"{result.mode}), hydrospice.calibration",
                 f"# apply: hydrospice run RIG.yaml --params {out.name}/calibrated.yaml"]
        for ps, v in zip(params, th):
            for t in ps.targets:
                lines.append(f"{t}: {_fmt(ps, v)}")
        (out / "calibrated.yaml").write_text("\n".join(lines) + "\n")
        files["overlay"] = str(out / "calibrated.yaml")
    else:
        lt = result.lookup
        if lt is not None:
            lt.save(out / "lookup.csv")
            files["lookup"] = str(out / "lookup.csv")
            od = out / "overlays"
            od.mkdir(exist_ok=True)
            for tr in result.tracks:
                lines = [f"# first-level parameters at point {tr['name']}"]
                for ps, v in zip(params, tr["theta"]):
                    for t in ps.targets:
                        lines.append(f"{t}: {_fmt(ps, v)}")
                safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in tr["name"])
                (od / f"{safe}.yaml").write_text("\n".join(lines) + "\n")
            files["overlays"] = str(od)
    # ---------------------------------------------------------------- per point
    recs = point_records(result)
    if recs:
        with open(out / "errors.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(recs[0]))
            w.writeheader()
            for r in recs:
                w.writerow({k: ("" if v is None else v) for k, v in r.items()})
        files["errors"] = str(out / "errors.csv")
    tables = error_tables(recs)
    (out / "error_tables.md").write_text(tables)
    files["error_tables"] = str(out / "error_tables.md")
    # ---------------------------------------------------------------- summary
    summary = summary_dict(result, recs)
    summary["files"] = files
    if result.problem.plots:
        try:
            files.update(plots(result, recs))
        except Exception as exc:       # a report must not lose the calibration
            result.notes.append(f"plots failed: {type(exc).__name__}: {exc}")
    summary["files"] = files
    summary["notes"] = result.notes
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=_jsonable))
    files["summary"] = str(out / "summary.json")
    result.summary = summary
    result.files = files
    return files


def _fmt(ps, v):
    return f"{ps.to_display(v):.8g} {ps.unit}" if ps.unit != "1" else f"{v:.8g}"


def _jsonable(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return str(o)


def summary_dict(result, recs):
    params = result.parameters
    info = {d["name"]: d for d in result.info}
    P = {}
    for ti, tr in enumerate(result.tracks):
        sp = result.spread[ti]["parameters"] if ti < len(result.spread) else {}
        block = {}
        for i, ps in enumerate(params):
            v = float(tr["theta"][i])
            s = sp.get(ps.name, {})
            d = {"value": v, "display": _fmt(ps, v), "unit": ps.unit,
                 "value_display": ps.to_display(v), "targets": ps.targets,
                 "bounds": [ps.lower, ps.upper], "bounds_display":
                     [ps.to_display(ps.lower), ps.to_display(ps.upper)],
                 "kind": info[ps.name]["kind"],
                 "acts_on": info[ps.name]["acts_on"]}
            for key in ("std", "rel_std", "identifiable", "population_std", "population_min",
                        "population_max", "stage"):
                if key in s:
                    d[key] = s[key]
            if "std" in s:
                d["std_display"] = ps.to_display(s["std"]) if ps.unit != "1" else s["std"]
            if "population_std" in s:
                d["population_std_display"] = ps.to_display(s["population_std"]) \
                    if ps.unit != "1" else s["population_std"]
            block[ps.name] = d
        P[tr["name"]] = block
    objective = {}
    for role in ("calibration", "validation"):
        rr = [r for r in recs if r["set"] in (role, "both")]
        o = {}
        for e in ("eta_v", "eta_hm"):
            errs = [r[f"err_{e}_pct"] for r in rr if r[f"err_{e}_pct"] is not None]
            if errs:
                o[e] = {"sum_relative": float(sum(errs) / 100), "max_pct": float(max(errs)),
                        "mean_pct": float(np.mean(errs)), "points": len(errs)}
        objective[role] = o
    d = {"problem": result.problem.name, "file": result.problem.file,
         "level": result.level, "mode": result.mode,
         "rig": result.problem.rig.map_payload.get("netlist"),
         "measurements": result.problem.measurements,
         "parameters": P if result.level == "first" else P.get("all points", P),
         "classification": result.info,
         "stages": [{k: v for k, v in s.items()} for s in result.stages],
         "identifiability": [sp.get("stages", []) for sp in result.spread],
         "confirmed": objective, "points": recs, "stats": result.stats}
    return d


def error_tables(recs) -> str:
    """Markdown: relative error (%) at the calibration points, speed x dp, per displacement
    (the seed's Tables 3 and 4)."""
    cal = [r for r in recs if r["set"] in ("calibration", "both")]
    out = ["# Relative errors at the calibration points (%)", ""]
    for e, title in (("eta_hm", "hydro-mechanical efficiency"),
                     ("eta_v", "volumetric efficiency")):
        if not any(r[f"err_{e}_pct"] is not None for r in cal):
            continue
        for V in sorted({r["V_frac"] for r in cal}, reverse=True):
            rows = [r for r in cal if r["V_frac"] == V]
            speeds = sorted({r["n_rpm"] for r in rows})
            dps = sorted({r["dp_bar"] for r in rows})
            out.append(f"## {title} ({e}), displacement {100 * V:.4g} %")
            out.append("")
            out.append("| speed [rpm] \\ dp [bar] | " + " | ".join(f"{d:g}" for d in dps) + " |")
            out.append("|---|" + "---|" * len(dps))
            for n in speeds:
                cells = []
                for dpv in dps:
                    m = [r for r in rows if r["n_rpm"] == n and r["dp_bar"] == dpv]
                    v = m[0][f"err_{e}_pct"] if m else None
                    cells.append("" if v is None else ("< 0.001" if v < 0.001 else f"{v:.3f}"))
                out.append(f"| {n:g} | " + " | ".join(cells) + " |")
            out.append("")
    return "\n".join(out) + "\n"


def plots(result, recs) -> dict:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle
    out = Path(result.out)
    files = {}
    # ---------------------------------------------------------------- convergence
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for s in result.stages:
        for j in s["jobs"]:
            h = j["history"]
            if h:
                ax.plot([x["gen"] for x in h], [max(x["best"], 1e-12) for x in h],
                        marker=".", label=j["name"] if len(s["jobs"]) <= 6 else None)
    ax.set_yscale("log")
    ax.set_xlabel("generation")
    ax.set_ylabel("best objective (sum of relative errors)")
    ax.set_title(f"{result.problem.name}: GA convergence")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=110)
    plt.close(fig)
    files["convergence"] = str(out / "convergence.png")
    # ---------------------------------------------------------------- error maps
    val = [r for r in recs if r["set"] in ("validation", "both")]
    cal = [r for r in recs if r["set"] in ("calibration", "both")]
    for e in ("eta_v", "eta_hm"):
        for V in sorted({r["V_frac"] for r in val}):
            rows = [r for r in val if r["V_frac"] == V and r[f"err_{e}_pct"] is not None]
            if not rows:
                continue
            x = np.array([r["n_rpm"] for r in rows])
            y = np.array([r["dp_bar"] for r in rows])
            z = np.array([r[f"err_{e}_pct"] for r in rows])
            fig, ax = plt.subplots(figsize=(6.0, 4.4))
            ok = len(rows) >= 3 and len(set(x)) > 1 and len(set(y)) > 1
            if ok:
                try:
                    cs = ax.tricontourf(x, y, z, levels=12, cmap="viridis")
                    fig.colorbar(cs, ax=ax, label=f"relative error {e} [%]")
                except Exception:
                    ok = False
            sc = ax.scatter(x, y, c=z, cmap="viridis", edgecolors="k", s=36, zorder=3)
            if not ok:
                fig.colorbar(sc, ax=ax, label=f"relative error {e} [%]")
            for xi, yi, zi in zip(x, y, z):
                ax.annotate(f"{zi:.2g}", (xi, yi), textcoords="offset points", xytext=(3, 3),
                            fontsize=6)
            cv = [r for r in cal if r["V_frac"] == V] or cal
            if cv:
                x0, x1 = min(r["n_rpm"] for r in cv), max(r["n_rpm"] for r in cv)
                y0, y1 = min(r["dp_bar"] for r in cv), max(r["dp_bar"] for r in cv)
                ax.add_patch(Rectangle((x0, y0), max(x1 - x0, 1e-9), max(y1 - y0, 1e-9),
                                       fill=False, ls="--", lw=1.6, ec="orange", zorder=4,
                                       label="calibration area"))
                ax.legend(loc="upper right", fontsize=7)
            ax.set_xlabel("speed n [rpm]")
            ax.set_ylabel("pressure difference dp [bar]")
            ax.set_title(f"relative error on {e}, displacement {100 * V:.4g} %")
            fig.tight_layout()
            name = f"error_map_{e}_V{100 * V:.0f}.png"
            fig.savefig(out / name, dpi=110)
            plt.close(fig)
            files[name[:-4]] = str(out / name)
    return files
