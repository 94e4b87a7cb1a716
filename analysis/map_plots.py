"""Plots of an operating map (matplotlib, Agg): efficiency contours, loss breakdown, ripple.

``plot_map(result_or_dataset, out_dir)`` writes, as PNG and SVG:

* ``efficiency_maps``: filled contours of eta_v, eta_hm and eta_t over speed n and pressure
  difference dp, one row per displacement (the layout of the seed's Fig. 17/18); one colour
  scale per efficiency for all displacements; the computed points are dots, points that did
  not reach periodic steady state are red crosses (and left out of the contours).
* ``loss_breakdown``: the volumetric losses (each leakage path as % of the theoretical flow,
  with 1 - eta_v marked) and the power losses (each loss term in kW: leakages as dp Q, torque
  terms as M w; the rest of P_hyd - P_mech as "throttling, compression, other"), along dp at
  the reference speed and along n at the reference pressure, full displacement.
* ``ripple``: torque and flow over the last shaft revolution at the reference speed for each
  dp, and the ripple (peak-to-peak / mean) against speed for each dp.

Input: a :class:`hydrospice.analysis.maps.MapResult`, an xarray Dataset from it, or the path
of a ``map.nc``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

__all__ = ["plot_map", "efficiency_maps", "loss_breakdown", "ripple_plots"]

ETAS = (("eta_v", r"volumetric efficiency $\eta_v$"),
        ("eta_hm", r"hydro-mechanical efficiency $\eta_{hm}$"),
        ("eta_t", r"total efficiency $\eta_t$"))


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.titlesize": 9.5, "axes.labelsize": 9,
                         "legend.fontsize": 7.5, "xtick.labelsize": 8, "ytick.labelsize": 8})
    return plt


def _dataset(obj):
    if hasattr(obj, "dataset") and callable(obj.dataset):
        return obj.dataset()
    if isinstance(obj, (str, Path)):
        return xr.load_dataset(obj, engine="scipy")
    return obj


def _save(fig, out: Path, name: str, formats):
    paths = []
    for ext in formats:
        p = out / f"{name}.{ext}"
        fig.savefig(p, dpi=130 if ext == "png" else None, bbox_inches="tight")
        paths.append(str(p))
    return paths


def _ref(values, target):
    values = np.asarray(values, float)
    return float(values[np.argmin(np.abs(values - target))])


def _pct(x):
    return f"{x * 100:.0f} %"


def efficiency_maps(ds, out: Path, formats=("png", "svg")):
    import matplotlib.ticker as mt
    plt = _plt()
    disp = list(ds["displacement"].values)[::-1]          # full displacement on top
    n = ds["n"].values
    dp = ds["dp"].values
    nr = len(disp)
    fig, axes = plt.subplots(nr, 3, figsize=(12.5, 3.1 * nr + 0.9), squeeze=False,
                             sharex=True, sharey=True)
    for j, (var, title) in enumerate(ETAS):
        if var not in ds:
            continue
        allv = ds[var].values
        fin = allv[np.isfinite(allv)]
        if fin.size == 0:
            continue
        lo, hi = float(np.nanmin(fin)), float(np.nanmax(fin))
        if hi - lo < 1e-6:
            lo, hi = lo - 5e-3, hi + 5e-3
        levels = mt.MaxNLocator(nbins=14).tick_values(lo, hi)
        for i, x in enumerate(disp):
            ax = axes[i, j]
            Z = ds[var].sel(displacement=x).values            # (dp, n)
            conv = ds["converged"].sel(displacement=x).values.astype(bool)
            N, P = np.meshgrid(n, dp)
            Zm = np.ma.masked_invalid(np.where(conv, Z, np.nan))
            cs = None
            if len(n) > 1 and len(dp) > 1 and Zm.count() >= 4:
                cs = ax.contourf(N, P, Zm, levels=levels, cmap="viridis", extend="both")
                cl = ax.contour(N, P, Zm, levels=levels[::2], colors="k", linewidths=0.5,
                                alpha=0.7)
                ax.clabel(cl, fmt=lambda v: f"{v:.3f}", fontsize=6.5, inline=True)
            else:
                cs = ax.scatter(N[conv], P[conv], c=Z[conv], cmap="viridis", vmin=lo,
                                vmax=hi, s=60, clip_on=False)
            ax.plot(N[conv], P[conv], ".", color="w", ms=3, mec="k", mew=0.4, clip_on=False)
            if (~conv).any():
                ax.plot(N[~conv], P[~conv], "x", color="red", ms=7, mew=1.6, clip_on=False,
                        label="not converged", zorder=5)
                ax.legend(loc="lower right", framealpha=0.85)
            ax.set_title(f"{title}, displacement {_pct(x)}")
            if i == nr - 1:
                ax.set_xlabel("speed n [rpm]")
            if j == 0:
                ax.set_ylabel(r"$\Delta p$ [bar]")
            ax.grid(alpha=0.25, lw=0.5)
        cb = fig.colorbar(cs, ax=list(axes[:, j]), orientation="horizontal", pad=0.07 / nr * 2,
                          fraction=0.04, aspect=35)
        cb.set_label(var)
        cb.ax.tick_params(labelsize=7)
    fig.suptitle(f"{ds.attrs.get('rig', '')}: efficiency maps "
                 f"({ds.attrs.get('operating_mode', '')} mode)", fontsize=11)
    paths = _save(fig, out, "efficiency_maps", formats)
    plt.close(fig)
    return paths


def _loss_terms(ds):
    return [v for v in ds.data_vars if v.startswith(("Q_loss_", "M_loss_", "P_loss_"))]


def _loss_power(ds, v, sel):
    """A loss term as a power (kW) at the selection: dp Q (flows), M w (torques), P."""
    y = ds[v].sel(**sel)
    if v.startswith("Q_loss_"):
        return y / 6e4 * ds["dp_eff"].sel(**sel) * 1e5 * 1e-3
    if v.startswith("M_loss_"):
        return y * ds["n"] * np.pi / 30 * 1e-3
    return y


def loss_breakdown(ds, out: Path, formats=("png", "svg")):
    plt = _plt()
    x_full = float(ds["displacement"].values.max())
    n_ref = _ref(ds["n"].values, 1000.0)
    dp_ref = _ref(ds["dp"].values, 200.0)
    terms = _loss_terms(ds)
    qterms = [v for v in terms if v.startswith("Q_loss_")]
    cmap = plt.get_cmap("tab10")
    colours = {v: cmap(k % 10) for k, v in enumerate(terms)}
    fig, axes = plt.subplots(2, 2, figsize=(12, 7.4))
    sweeps = [("dp", {"displacement": x_full, "n": n_ref}, ds["dp"].values,
               rf"$\Delta p$ [bar] at n = {n_ref:g} rpm"),
              ("n", {"displacement": x_full, "dp": dp_ref}, ds["n"].values,
               rf"speed n [rpm] at $\Delta p$ = {dp_ref:g} bar")]
    for i, (axis, sel, xs, xlabel) in enumerate(sweeps):
        pos = np.arange(len(xs))
        # volumetric: % of Q_th
        ax = axes[i, 0]
        bottom = np.zeros(len(xs))
        Qth = ds["Q_th"].sel(**sel).values
        for v in qterms:
            y = np.nan_to_num(ds[v].sel(**sel).values / Qth * 100)
            if not np.any(y > 0):
                continue
            ax.bar(pos, y, 0.65, bottom=bottom, color=colours[v], label=v[7:] + " leakage")
            bottom += y
        if "eta_v" in ds:
            ax.plot(pos, (1 - ds["eta_v"].sel(**sel).values) * 100, "kD", ms=5,
                    label=r"$1-\eta_v$ (port flows)")
        if "eta_v_drain" in ds:
            ax.plot(pos, (1 - ds["eta_v_drain"].sel(**sel).values) * 100, "w^", mec="k",
                    ms=5, label=r"$1-\eta_{v}$ (drain)")
        ax.set_ylabel(r"volumetric loss [% of $Q_{th}$]")
        # power: kW
        ax2 = axes[i, 1]
        bottom = np.zeros(len(xs))
        for v in terms:
            y = np.nan_to_num(_loss_power(ds, v, sel).values)
            if not np.any(np.abs(y) > 0):
                continue
            lab = v[7:] + (" leakage (dp Q)" if v.startswith("Q_") else
                           " (M w)" if v.startswith("M_") else "")
            ax2.bar(pos, y, 0.65, bottom=bottom, color=colours[v], label=lab)
            bottom += y
        if "P_loss" in ds:
            total = np.nan_to_num(ds["P_loss"].sel(**sel).values)
            rest = total - bottom
            ax2.bar(pos, rest, 0.65, bottom=bottom, color="0.75", hatch="//", edgecolor="0.4",
                    lw=0.5, label="throttling, compression, other")
            ax2.plot(pos, total, "k_", ms=18, mew=1.5, label=r"$P_{loss} = |P_{hyd}-P_{mech}|$")
        ax2.set_ylabel("power loss [kW]")
        conv = ds["converged"].sel(**sel).values.astype(bool)
        for a in (ax, ax2):
            a.set_xticks(pos, [f"{x:g}" + ("" if c else "\n(not conv.)") for x, c in
                               zip(xs, conv)])
            a.set_xlabel(xlabel)
            a.grid(axis="y", alpha=0.3)
            a.axhline(0, color="k", lw=0.6)
            lo, hi = a.get_ylim()           # head room for the legend above the bars
            a.set_ylim(lo, hi + 0.45 * (hi - lo))
            a.legend(loc="upper left", ncol=2, framealpha=0.9)
    axes[0, 0].set_title(f"volumetric losses, displacement {_pct(x_full)}")
    axes[0, 1].set_title(f"power losses, displacement {_pct(x_full)}")
    fig.suptitle(f"{ds.attrs.get('rig', '')}: loss breakdown", fontsize=11)
    fig.tight_layout()
    paths = _save(fig, out, "loss_breakdown", formats)
    plt.close(fig)
    return paths


def ripple_plots(ds, out: Path, formats=("png", "svg")):
    plt = _plt()
    traces = [k for k in ("torque_trace", "flow_trace") if k in ds]
    if not traces:
        return []
    x_full = float(ds["displacement"].values.max())
    n_ref = _ref(ds["n"].values, 1000.0)
    fig, axes = plt.subplots(2, len(traces), figsize=(6.2 * len(traces), 7.2), squeeze=False)
    cmap = plt.get_cmap("plasma")
    dps = ds["dp"].values
    col = {dp: cmap(0.1 + 0.8 * k / max(1, len(dps) - 1)) for k, dp in enumerate(dps)}
    ang = ds["angle"].values
    for j, k in enumerate(traces):
        q = k[:-6]
        unit = ds[k].attrs.get("units", "")
        ax = axes[0, j]
        for dp in dps[::-1]:
            y = ds[k].sel(displacement=x_full, n=n_ref, dp=dp).values
            if np.all(np.isnan(y)):
                continue
            ax.plot(ang, y, color=col[dp], lw=1.1, label=rf"$\Delta p$ = {dp:g} bar")
        ax.set_xlim(ang[0], ang[-1])
        ax.set_xticks(np.arange(0, 361, 45))
        ax.set_xlabel("shaft angle over the last revolution [deg]")
        ax.set_ylabel(f"{q} [{unit}]")
        ax.set_title(f"{q} over one revolution, n = {n_ref:g} rpm, displacement {_pct(x_full)}")
        ax.grid(alpha=0.3)
        ax = axes[1, j]
        r = f"{q}_ripple"
        if r in ds:
            for dp in dps[::-1]:
                y = ds[r].sel(displacement=x_full, dp=dp).values * 100
                ax.plot(ds["n"].values, y, "o-", color=col[dp], ms=4, lw=1.1,
                        label=rf"$\Delta p$ = {dp:g} bar")
            ax.set_xlabel("speed n [rpm]")
            ax.set_ylabel(f"{q} ripple, peak-to-peak / mean [%]")
            ax.set_title(f"{q} ripple, displacement {_pct(x_full)}")
            ax.grid(alpha=0.3)
    h, lab = axes[0, 0].get_legend_handles_labels()
    fig.suptitle(f"{ds.attrs.get('rig', '')}: torque and flow ripple", fontsize=11)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.legend(h[::-1], lab[::-1], loc="lower center", ncol=len(h), frameon=False)
    paths = _save(fig, out, "ripple", formats)
    plt.close(fig)
    return paths


def plot_map(result, out, formats=("png", "svg")) -> list[str]:
    """Every map plot into ``out``; returns the files written."""
    ds = _dataset(result)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    paths += efficiency_maps(ds, out, formats)
    paths += loss_breakdown(ds, out, formats)
    paths += ripple_plots(ds, out, formats)
    return paths
