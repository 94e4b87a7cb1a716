"""The result of a diagnosis (``Diagnosis``): its text, table, JSON, report and plots.

    d = diagnose("rig.yaml", meas, free=["unit.pgap.h_PC"])     # analysis.diagnose
    print(d.text())                     # ranked table, one plain sentence per candidate
    d.write("out/diagnose")             # plots (PNG + SVG), report.html, report.json, CSV
"""
from __future__ import annotations

import html
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .candidates import BIC_GAIN, CandidateResult
from .compare import Comparison, Measurements
from .fit import DEFAULT_NOISE, FitResult
from .report import _f, _plt, _save, html_page, plot_error_maps, plot_residuals


@dataclass
class Diagnosis:
    """What ``diagnose`` found: the model as given (``initial``) and re-fitted (``baseline``),
    the residual's structure, the candidates ranked by BIC (``results``), the verdict and
    the best candidate with the comparison before and after adding it."""
    meas: Measurements
    channels: list
    sigma: dict
    initial: FitResult
    baseline: FitResult
    base_free: list
    structure: list
    results: list
    baseline_ok: bool
    crit: float
    verdict: str
    best: CandidateResult | None
    ties: list
    before: Comparison
    after: Comparison | None
    wall: float
    netlist: str = ""

    # ------------------------------------------------------------------ text
    def carrier(self) -> str:
        """Which efficiency (channel) carries the residual, in one sentence."""
        above = sorted([s for s in self.structure if s.above_noise],
                       key=lambda s: -s.rms / self.sigma.get(s.channel, DEFAULT_NOISE))
        quiet = [s.channel for s in self.structure if not s.above_noise]
        if not above:
            return "Every channel agrees with the measurements within the noise."
        head = ", ".join(f"{s.channel} (RMS {s.rms * 100:.2f} %)" for s in above)
        tail = f"; {', '.join(quiet)} {'is' if len(quiet) == 1 else 'are'} at the noise " \
               f"level" if quiet else ""
        return f"The residual is carried by {head}{tail}."

    def sentence(self, r: CandidateResult) -> str:
        c = r.cand
        if r.status != "ok":
            return f"{c.title}: {r.status} ({r.reason})."
        vals = ", ".join(f"{fp.label.split('.')[-1]} = {fp.display(r.values[fp.label])}"
                         for fp in r.free)
        lim = (" (at the limit of its physical range: " + ", ".join(r.at_limit) + ")") \
            if r.at_limit else ""
        b = self.baseline
        return (f"{c.title} ({vals}{lim}) {r.verdict}: the RMS error falls from "
                f"{b.rms(self.channels) * 100:.2f} % to {r.rms_all * 100:.2f} % (noise "
                f"{_noise_text(self.sigma, self.channels)}), BIC gain {r.d_bic:.1f}, signature "
                f"match {r.cosine:.2f}{'' if r.refined else ' [screened]'}.")

    def table(self) -> pd.DataFrame:
        rows = []
        b = self.baseline
        for i, r in enumerate(self.results):
            row = {"rank": i + 1 if r.status == "ok" else None, "candidate": r.cand.key,
                   "acts on": r.cand.acts_on,
                   "parameters": ", ".join(
                       f"{fp.label.split('.')[-1]}={fp.display(r.values[fp.label])}"
                       for fp in r.free) if r.values else r.reason,
                   "RMS before [%]": b.rms(self.channels) * 100,
                   "RMS after [%]": r.rms_all * 100}
            for ch in self.channels:
                row[f"{ch} after [%]"] = r.rms.get(ch, np.nan) * 100
            row.update({"dBIC": r.d_bic, "BIC": r.bic, "AIC": r.aic, "chi2_red": r.chi2_red,
                        "signature": r.cosine,
                        "fit": ("joint" if r.refined else "screened") if r.status == "ok" else "-",
                        "verdict": r.verdict if r.status == "ok" else r.status})
            rows.append(row)
        return pd.DataFrame(rows)

    def text(self) -> str:
        b, i0 = self.baseline, self.initial
        lines = [f"Diagnosis of {self.netlist} against {self.meas.source} "
                 f"({len(self.meas)} points, channels {', '.join(self.channels)}, noise "
                 f"{_noise_text(self.sigma, self.channels)})"]
        if self.meas.excluded:
            lines.append(f"  {len(self.meas.excluded)} rows excluded:")
            lines += ["    " + m for m in self.meas.excluded]
        lines += [f"  warning: {w}" for w in getattr(self.meas, "warnings", [])]
        lines.append(f"  model as given: RMS {i0.rms(self.channels) * 100:.3f} %"
                     + "".join(f", {c} {i0.rms([c]) * 100:.3f} %" for c in self.channels))
        if self.base_free:
            lines.append(f"  baseline re-fitted over {', '.join(fp.label for fp in self.base_free)}"
                         f": RMS {b.rms(self.channels) * 100:.3f} %"
                         + "".join(f", {c} {b.rms([c]) * 100:.3f} %" for c in self.channels)
                         + "  (" + ", ".join(f"{fp.label} = {fp.display(b.values[fp.label])}"
                                             for fp in self.base_free) + ")")
        lines.append(f"  reduced chi-square {b.chi2_red:.2f} (noise level: below {self.crit:.2f})")
        lines.append("")
        lines.append("Where it fails:")
        lines.append("  " + self.carrier())
        for s in self.structure:
            lines.append("  " + s.words)
        lines.append("")
        lines.append("Candidates, ranked by BIC:")
        t = self.table()
        cols = ["rank", "candidate", "parameters", "RMS after [%]", "dBIC", "signature", "fit",
                "verdict"]
        with pd.option_context("display.width", 200, "display.max_colwidth", 60):
            lines += ["  " + ln for ln in t[cols].to_string(
                index=False, float_format=lambda x: f"{x:.3g}", na_rep="-").splitlines()]
        lines.append("")
        for r in self.results:
            lines.append("  - " + self.sentence(r))
        lines.append("")
        lines.append("Verdict: " + self.verdict)
        if self.best is not None and self.best.explains:
            lines.append("Add it to the rig with this line under components:")
            lines.append("    " + self.best.line)
        return "\n".join(lines)

    # ------------------------------------------------------------------ files
    def to_json(self) -> dict:
        b = self.baseline
        return {
            "netlist": self.netlist, "measurements": self.meas.source,
            "channels": self.channels, "noise": self.sigma, "excluded": self.meas.excluded,
            "verdict": self.verdict, "baseline_at_noise_level": self.baseline_ok,
            "bic_gain_required": BIC_GAIN, "chi2_red_limit": self.crit,
            "best": self.best.cand.key if self.best is not None and self.best.explains else None,
            "indistinguishable": [r.cand.key for r in self.ties],
            "initial": {"rms": self.initial.rms(self.channels)},
            "baseline": {"rms": b.rms(self.channels), "bic": b.bic(), "aic": b.aic(),
                         "chi2_red": b.chi2_red,
                         "rms_per_channel": {c: b.rms([c]) for c in self.channels},
                         "parameters": {fp.label: b.values[fp.label] for fp in self.base_free}},
            "carried_by": [s.channel for s in self.structure if s.above_noise],
            "structure": [{"channel": s.channel, "rms": s.rms, "mean": s.mean, "terms": s.terms,
                           "coefficients": s.coef, "r2": s.r2, "above_noise": s.above_noise,
                           "speed": s.speed, "pressure": s.pressure, "text": s.words}
                          for s in self.structure],
            "candidates": [{
                "key": r.cand.key, "title": r.cand.title, "acts_on": r.cand.acts_on,
                "source": r.cand.source, "status": r.status, "reason": r.reason,
                "parameters": {k: _f(v) for k, v in r.values.items()},
                "base_parameters": {k: _f(v) for k, v in r.base_values.items()},
                "rms_before": b.rms(self.channels), "rms_after": _f(r.rms_all),
                "rms_after_per_channel": {k: _f(v) for k, v in r.rms.items()},
                "bic": _f(r.bic), "aic": _f(r.aic), "bic_gain": _f(r.d_bic),
                "chi2_red": _f(r.chi2_red), "signature_match": _f(r.cosine),
                "at_limit": r.at_limit, "fit": "joint" if r.refined else "screened",
                "verdict": r.verdict, "line": r.line, "sentence": self.sentence(r)}
                for r in self.results],
            "before": self.before.to_json(),
            "after": self.after.to_json() if self.after is not None else None,
            "wall_s": self.wall,
        }

    def write(self, out) -> dict:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        files = {}
        cmps = [self.before] + ([self.after] if self.after is not None else [])
        files["residuals"] = plot_residuals(cmps, out, "residuals_before_after",
                                            channels=self.channels, noise=self.sigma)
        files["maps"] = plot_error_maps(cmps, out, "error_maps_before_after",
                                        channels=self.channels)
        files["ranking"] = _plot_ranking(self, out)
        self.table().to_csv(out / "candidates.csv", index=False, float_format="%.6g")
        (out / "diagnosis.txt").write_text(self.text() + "\n")
        js = out / "report.json"
        js.write_text(json.dumps(self.to_json(), indent=1))
        sections = [
            ("Verdict", f"<p class='verdict'>{_html_escape(self.verdict)}</p>" +
             (f"<pre>{_html_escape(self.best.line)}</pre>" if self.best is not None
              and self.best.explains else "")),
            ("Where it fails", f"<p><b>{_html_escape(self.carrier())}</b></p>" +
             "".join(f"<p>{_html_escape(s.words)}</p>" for s in self.structure)),
            ("Candidates, ranked", self.table()),
            ("", "<ul>" + "".join(f"<li>{_html_escape(self.sentence(r))}</li>"
                                  for r in self.results) + "</ul>"),
            ("Residual against speed and pressure, before and after", files["residuals"][0]),
            ("Error maps, before and after", files["maps"][0]),
            ("Error fall per candidate", files["ranking"][0]),
            ("Baseline: every point", self.before.table()),
        ]
        if self.after is not None:
            sections.append((f"With {self.best.cand.key}: every point", self.after.table()))
        page = out / "report.html"
        page.write_text(html_page("Diagnosis: which effect does the model miss?", sections))
        files["html"], files["json"] = page, js
        return files


def _html_escape(s):
    return html.escape(str(s))


def _noise_text(sigma, channels):
    vals = sorted({sigma[c] for c in channels})
    return " / ".join(f"{v * 100:.2g} %" for v in vals)


def _plot_ranking(d: Diagnosis, out):
    plt = _plt()
    ok = [r for r in d.results if r.status == "ok"]
    fig, ax = plt.subplots(figsize=(8, 0.45 * len(ok) + 1.5))
    y = np.arange(len(ok))[::-1]
    b = d.baseline.rms(d.channels) * 100
    ax.barh(y, [r.rms_all * 100 for r in ok],
            color=["tab:green" if r.explains else "tab:orange" if r.verdict.startswith("explains")
                   else "tab:gray" for r in ok])
    ax.axvline(b, color="k", ls="--", label=f"baseline {b:.2f} %")
    noise = np.sqrt(np.mean([d.sigma[c] ** 2 for c in d.channels])) * 100
    ax.axvline(noise, color="tab:blue", ls=":", label=f"noise {noise:.2g} %")
    ax.set_yticks(y, [r.cand.key for r in ok])
    ax.set_xlabel("RMS relative error after adding the candidate [%]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, Path(out), "candidates")
