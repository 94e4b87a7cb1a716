"""Report helpers shared by compare, diagnose and the time series: matplotlib off-screen,
figures saved as PNG and SVG, error maps over (n, dp) and residual plots of comparisons, and
self-contained HTML pages (images inlined). A comparison here is anything with the fields of
``analysis.comparison.Comparison`` (points, errors, channels, label)."""
from __future__ import annotations

import base64
import re
from pathlib import Path

import numpy as np
import pandas as pd


def _f(x):
    x = float(x)
    return x if np.isfinite(x) else None



def _slug(s):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(s)).strip("_") or "model"



def _plt():
    """pyplot on the off-screen backend (chosen when the first figure is made, not on
    import: a user's own session keeps its backend until a report is written)."""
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


# ============================================================================ HTML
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
