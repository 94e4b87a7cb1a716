#!/usr/bin/env python3
"""Regenerate tests/data/measurements_sh7v55_pump_synthetic.csv: synthetic measurements of the
SH7V55-like full hydro-mechanical unit as a PUMP (netlists/sh7v55_pump_rig.yaml with its map
spec sh7v55_pump_rig_map.yaml), made by the model itself with hydrospice.calibration.
synthetic.write_synthetic.

    python tests/data/make_pump_synthetic.py [--out PATH] [--workers 2]

What it does (everything the file's header comment states):

* truth: the unit's defaults (netlists/sh7v55_unit.yaml) except TRUTH below - the valve-plate
  film h_CV (both kidneys' leakage and the block's viscous moment, Eq. 32: all three model
  parameters it feeds), the ball-joint friction f_pi_sh (Eq. 18) and the bearings'
  rolling-friction factor f_roll (SKF model);
* points: 9 calibration points, 500 / 1000 / 1500 rpm x 50 / 150 / 225 bar (set "both", as
  the motor file tests/data/measurements_sh7v55_synthetic.csv), and 3 validation points
  (750 rpm / 100 bar, 2000 rpm / 200 bar, 250 rpm / 200 bar), all at full displacement;
  tank (suction) at 1 bar absolute, so p_A = 1 bar + dp (A delivers), p_B = 1 bar;
* simulation: each point from a cold start to periodic steady state, cycle means converged
  to 1e-6 between revolutions, integrator rtol = atol = 1e-7, JIT-compiled (cache);
* noise: eta_v and eta_hm each times (1 + 0.002 N(0, 1)), numpy default_rng(SEED).

~30 s on 2 workers (the JIT build of the pump rig's integrator once, ~5 s, if not cached).
Regenerate after any change of the model that moves the efficiencies (tests that use the
file compare against the model at these truth values).

Check: every row must have p_A > p_B (A delivers), have converged and have both efficiencies
in (0, 1), else nothing is kept. (calibration.synthetic at commit 25aa44b built a pump point
with p_A = p_low + dp, p_B = p_low but high_port "B", so the calibration rig set the tank
to p_low + dp and the load to p_low: the pump rig ran as a motor fed at B, eta_v 1.0005,
eta_hm 1.07 at 1000 rpm / 150 bar; the rig-based rewrite takes the ports from the spec's
``meters:`` and gives the map's values.)
"""
from __future__ import annotations

import argparse
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
MAP = ROOT / "netlists" / "sh7v55_pump_rig_map.yaml"
OUT = HERE / "measurements_sh7v55_pump_synthetic.csv"

#: model parameter -> truth value (the unit's defaults: h_CV 15 um, f_pi_sh 0.08, f_roll 1.0)
TRUTH = {"unit.gap_A.h_CV": "17 um", "unit.gap_B.h_CV": "17 um", "unit.block.h_CV": "17 um",
         "unit.pistons.f_pi_sh": 0.07, "unit.shaft.f_roll": 0.8}
CALIBRATION = [(n, dp, 1.0) for n in (500, 1000, 1500) for dp in (50, 150, 225)]
VALIDATION = [(750, 100, 1.0), (2000, 200, 1.0), (250, 200, 1.0)]
NOISE = 0.002
SEED = 11
RTOL = 1e-7          # integrator rtol = atol
TOL = 1e-6           # periodic convergence of the cycle means

COMMENT = (
    "synthetic measurements made by the full hydro-mechanical model as a PUMP "
    "(netlists/sh7v55_pump_rig.yaml with sh7v55_pump_rig_map.yaml, "
    "hydrospice.calibration.synthetic.write_synthetic; regenerate: python "
    "tests/data/make_pump_synthetic.py)\n"
    "truth: the unit's defaults (netlists/sh7v55_unit.yaml) except h_CV = 17 um (unit.gap_A, "
    "unit.gap_B, unit.block: both kidneys' leakage and Eq. 32), f_pi_sh = 0.07 (Eq. 18), "
    "f_roll = 0.8 (bearings)\n"
    "pump turning in +phi: A delivers (p_A = 1 bar + dp), B sucks from the tank at 1 bar "
    "absolute; efficiencies with dp at the unit's ports (p_high_port, p_low_port); full "
    "displacement; calibration points 500/1000/1500 rpm x 50/150/225 bar "
    "(set both), validation 750 rpm/100 bar, 2000/200, 250/200\n"
    f"eta_v and eta_hm with {NOISE * 100:g} % relative Gaussian noise (numpy default_rng, "
    f"seed {SEED}); cold start per point, rtol = atol {RTOL:g}, periodic to {TOL:g}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    import hydrospice.library  # noqa: F401
    from hydrospice.calibration import synthetic
    pts = [p + ("both",) for p in CALIBRATION] + [p + ("validation",) for p in VALIDATION]
    tmp = a.out.with_name(a.out.name + ".part")
    path, rows = synthetic.write_synthetic(tmp, MAP, TRUTH, pts, noise=NOISE, seed=SEED,
                                           comment=COMMENT, workers=a.workers, rtol=RTOL,
                                           tol=TOL, jit=True)
    bad = [r["point"] for r in rows if not r["converged"] or not r["p_A"] > r["p_B"]
           or not 0 < r["eta_v_true"] < 1 or not 0 < r["eta_hm_true"] < 1]
    for r in rows:
        print(f"{r['point']:>4} {r['n'] * 30 / 3.141592653589793:6.0f} rpm "
              f"{(r['p_A'] - r['p_B']) / 1e5:5.0f} bar  eta_v {r['eta_v_true']:.6f} "
              f"eta_hm {r['eta_hm_true']:.6f}  converged {r['converged']}")
    if bad:
        raise SystemExit(f"not converged, A not the high-pressure port or an efficiency "
                         f"outside (0, 1): {bad} (kept in {path} for a look)")
    path.replace(a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
