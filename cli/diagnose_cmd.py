"""``hydrospice compare`` and ``hydrospice diagnose`` (docs/diagnosis.md).

    hydrospice compare RIG.yaml MEAS.csv [--before OLD.yaml] [--fit PARAM[=LO:HI] ...]
    hydrospice diagnose RIG.yaml MEAS.csv [--free PARAM[=LO:HI] ...] [--noise 0.2%]
    hydrospice diagnose --list                      the candidate effects (with plugins)

``compare`` evaluates the rig at every measured point and writes the per-point errors, error
maps over (n, dp) and residual plots (PNG + SVG), report.html and report.json; with
``--before`` it compares two models side by side (e.g. before and after adding an effect),
each optionally re-calibrated (``--fit`` / ``--before-fit``: local least squares).
``diagnose`` ranks the candidate effects that could explain the residual.
"""
from __future__ import annotations

import sys
from pathlib import Path

from hydrospice.ports.errors import HydrospiceError


def _kv(items, what):
    out = {}
    for kv in items or []:
        if "=" not in kv:
            raise HydrospiceError(f"{what} expects KEY=VALUE, got {kv!r}")
        k, v = kv.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def _noise(s):
    """'0.2%' -> 0.002, '0.002' -> 0.002, 'eta_v=0.2%,eta_hm=0.5%' -> dict."""
    def one(x):
        x = x.strip()
        try:
            return float(x[:-1]) / 100 if x.endswith("%") else float(x)
        except ValueError:
            raise HydrospiceError(f"--noise: cannot read {x!r} (e.g. 0.2% or 0.002)") from None
    if s is None:
        return 0.002
    if "=" in s:
        d = {}
        for part in s.split(","):
            k, _, v = part.partition("=")
            d[k.strip()] = one(v)
        return d
    return one(s)


def _common(p, meas=True):
    p.add_argument("netlist", nargs="?", help="rig netlist (YAML)")
    if meas:
        p.add_argument("measurements", nargs="?", help="measurement CSV (docs/diagnosis.md)")
    p.add_argument("--out", help="output folder")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="netlist override")
    p.add_argument("--params", action="append", metavar="OVERLAY.yaml", help="netlist overlay")
    p.add_argument("--spec", metavar="SPEC.yaml",
                   help="the rig spec (default: beside the netlist, or derived from it)")
    p.add_argument("--periodic", action="append", metavar="KEY=VALUE",
                   help="periodic setting replacing the spec's (tol, rtol, n_per_period, ...)")
    p.add_argument("--plugin", action="append", metavar="FILE.py",
                   help="your own component / candidate file (also: HYDROSPICE_PLUGINS)")
    p.add_argument("--mode", default="motor", help="mode of rows without one (pump|motor)")
    p.add_argument("--n-per-period", type=int, default=None,
                   help="output points per period (default: the spec's)")
    p.add_argument("--rtol", type=float, default=None, help="integrator tolerance")
    p.add_argument("--quiet", action="store_true")


def _periodic(args):
    """--periodic KEY=VALUE ... as {key: YAML value}."""
    import yaml
    return {k: yaml.safe_load(v) for k, v in _kv(args.periodic, "--periodic").items()}


def _settings(args):
    return {"rtol": args.rtol, "atol": args.rtol} if args.rtol else None


def _need(args, *names):
    for n in names:
        if not getattr(args, n, None):
            raise HydrospiceError(f"missing argument: {n.upper()}")


def _measurements(args):
    """The plugins named on the command line imported, then the measurement file read (its
    V_g_max from the rig when the file has none)."""
    from hydrospice.analysis.compare import read_measurements, rig_V_g_max
    from hydrospice.analysis.effects_catalog import discover_plugins
    _need(args, "netlist", "measurements")
    discover_plugins(args.plugin)
    return read_measurements(args.measurements, default_mode=args.mode, V_g_max=rig_V_g_max(
        args.netlist, args.params or (), _kv(args.set, "--set"), spec=args.spec))


def _model_comparison(args, meas, netlist, overlays, sets, fit, label, noise, th, series):
    """(rig, comparison, 'fitted values' text) of one model of ``hydrospice compare``,
    re-calibrated first over ``fit`` when given."""
    from hydrospice.analysis.compare import compare, open_rig
    from hydrospice.analysis.fit import comparison_of, recalibrate
    rig = open_rig(netlist, overlays=overlays or [], overrides=_kv(sets, "--set"),
                   spec=args.spec, periodic=_periodic(args), n_per_period=args.n_per_period,
                   settings=_settings(args))
    if not fit:
        pts = meas.data
        return rig, compare(rig, meas, threshold=th, label=label, points=pts), ""
    fr = recalibrate(rig, meas, fit, noise=noise)
    c = comparison_of(fr, label)
    c.threshold = th
    fitted = ", ".join(f"{fp.label} = {fp.display(fr.values[fp.label])}"
                       for fp in fr.problem.free)
    if series is not None:         # the periodic states at the fitted values
        rig.evaluate(fr.problem.points, fr.params)
    return rig, c, fitted


def _print_compare(args, meas, cmps, notes, th, sc, files):
    """The summary of ``hydrospice compare`` on the terminal."""
    from hydrospice.analysis.compare import format_summary
    print(f"{len(meas)} points of {meas.source}")
    for n in notes:
        print(n)
    print(format_summary(cmps))
    for c in cmps:
        b = c.beyond()
        print(f"{c.label}: {len(b)} of {len(c.points)} points beyond {th * 100:g} %")
        if len(b) and not args.quiet:
            print(b.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    if sc is not None:
        t = sc.table()
        if len(t):
            print("time series over the shaft angle (error = model - measured):")
            print(t[["point", "channel", "unit", "samples", "rms_error", "max_abs_error",
                     "mean_offset", "ripple_measured", "ripple_model", "lag [deg]"]]
                  .to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    print(f"wrote {files['html']} (and report.json, error tables, maps, residual plots"
          + (", series overlays" if sc is not None else "") + ")")


def cmd_compare(args):
    from hydrospice.analysis.compare import write_compare_report
    from hydrospice.analysis.series import compare_series, read_series
    meas = _measurements(args)
    for m in meas.excluded:
        print(f"excluded: {m}")
    for m in meas.warnings:
        print(f"warning: {m}")
    noise = _noise(args.noise)
    th = float(args.threshold) / 100
    series = None
    if getattr(args, "series", None):
        series = read_series(args.series, meas)
        for m in series.rejected:
            print(f"excluded: {m}")
    cmps, notes = [], []
    if args.before:
        _, c0, f0 = _model_comparison(args, meas, args.before, args.before_params,
                                      args.before_set, args.before_fit, args.before_label,
                                      noise, th, series)
        cmps.append(c0)
        if f0:
            notes.append(f"{args.before_label}: re-calibrated {f0}")
    label = args.label or ("after" if args.before else "model")
    rig, c1, f1 = _model_comparison(args, meas, args.netlist, args.params, args.set, args.fit,
                                    label, noise, th, series)
    cmps.append(c1)
    if f1:
        notes.append(f"{label}: re-calibrated {f1}")
    out = Path(args.out or Path("out") / f"compare_{Path(args.netlist).stem}")
    sc = compare_series(rig, meas, series, label=label) if series is not None else None
    files = write_compare_report(cmps, out, notes=notes, series=sc)
    _print_compare(args, meas, cmps, notes, th, sc, files)
    return 0


def cmd_diagnose(args):
    from hydrospice.analysis.diagnose import diagnose
    from hydrospice.analysis.effects_catalog import catalog
    if args.list:
        for c in catalog(plugins=args.plugin):
            ps = ", ".join(f"{p.name} [{p.lo:g}, {p.hi:g}]" for p in c.params)
            print(f"{c.key:20s} {c.acts_on:7s} {c.title} ({ps}; {c.source})")
        return 0
    meas = _measurements(args)
    keys = [k.strip() for k in args.candidates.split(",")] if args.candidates else None
    log = None if args.quiet else (lambda m: print(m, flush=True))
    d = diagnose(args.netlist, meas, free=args.free or (), noise=_noise(args.noise),
                 candidates=keys, plugins=args.plugin or (), refine=args.refine,
                 prune=not args.all, overlays=args.params or (),
                 overrides=_kv(args.set, "--set"), spec=args.spec, periodic=_periodic(args),
                 n_per_period=args.n_per_period, settings=_settings(args), log=log)
    out = Path(args.out or Path("out") / f"diagnose_{Path(args.netlist).stem}")
    files = d.write(out)
    print()
    print(d.text())
    print(f"\nwrote {files['html']}, {files['json']} and the plots in {out} ({d.wall:.0f} s)")
    return 0


def register(sub):
    """Add the ``compare`` and ``diagnose`` sub-commands to the ``hydrospice`` parser."""
    c = sub.add_parser("compare", help="compare a rig model with measurements (before/after)")
    _common(c)
    c.add_argument("--threshold", default="1", help="list points beyond this error [%%]")
    c.add_argument("--fit", action="append", metavar="PARAM[=LO:HI]",
                   help="re-calibrate this parameter first (local least squares)")
    c.add_argument("--noise", default=None, help="measurement noise for --fit (0.2%%)")
    c.add_argument("--label", default=None,
                   help="name of this model in the report (default: after / model)")
    c.add_argument("--before", metavar="NETLIST", help="a second model shown side by side")
    c.add_argument("--before-set", action="append", metavar="KEY=VALUE")
    c.add_argument("--before-params", action="append", metavar="OVERLAY.yaml")
    c.add_argument("--before-fit", action="append", metavar="PARAM[=LO:HI]")
    c.add_argument("--before-label", default="before")
    c.add_argument("--series", metavar="SERIES.csv",
                   help="time series over the shaft angle (torque, pressure ripple) of some "
                        "measured points: overlays and the error over the angle "
                        "(docs/measurements.md)")
    c.set_defaults(fn=cmd_compare)
    d = sub.add_parser("diagnose", help="which physical effect does the model miss?")
    _common(d)
    d.add_argument("--free", action="append", metavar="PARAM[=LO:HI]",
                   help="base parameter re-fitted with every candidate (glob: unit.gap_*.h_CV)")
    d.add_argument("--noise", default=None, help="relative measurement noise (0.2%%, or "
                                                 "eta_v=0.2%%,eta_hm=0.5%%)")
    d.add_argument("--candidates", help="comma-separated candidate keys (default: all)")
    d.add_argument("--refine", type=int, default=2,
                   help="best screened candidates re-fitted jointly with --free")
    d.add_argument("--all", action="store_true",
                   help="also try candidates on an efficiency that is at the noise level")
    d.add_argument("--list", action="store_true", help="list the candidate effects")
    d.set_defaults(fn=cmd_diagnose)
    return sub


add_parser = register   # the name cli/main.py calls


if __name__ == "__main__":  # pragma: no cover
    import argparse
    ap = argparse.ArgumentParser(prog="hydrospice")
    register(ap.add_subparsers(dest="cmd", required=True))
    a = ap.parse_args()
    sys.exit(a.fn(a))
