"""Efficiency definitions of a hydrostatic unit, written once (used by benches and reports).

Standard definitions (ISO 4391 terms; e.g. Ivantysyn & Ivantysynova, Hydrostatic Pumps and
Motors, 2001, ch. 3), with the geometric displacement V_g per revolution
(``laws.geometric_displacement``: V_g = n_p A_pi 2 R_A sin(beta)):

    theoretical flow    Q_th = V_g |w| / (2 pi)          (w: shaft speed, rad/s)
    theoretical torque  M_th = V_g |dp| / (2 pi)         (dp = p_HP - p_LP, at the unit's ports)

Pump (shaft torque M drives, flow Q_HP delivered out of the high-pressure port):

    eta_v  = Q_HP / Q_th
    eta_hm = M_th / |M|
    eta_t  = |dp| Q_HP / (|M| |w|) = eta_v eta_hm

Motor (flow Q_HP enters the high-pressure port, torque M delivered to the load):

    eta_v  = Q_th / Q_HP
    eta_hm = |M| / M_th
    eta_t  = |M| |w| / (|dp| Q_HP) = eta_v eta_hm

All arguments are magnitudes (absolute values are taken, so either direction of rotation
works); they should be MEAN values over whole revolutions (instantaneous values of a
piston machine ripple at n_p times the shaft frequency). The drain enters through the
port flows: at periodic steady state Q_HP = Q_LP + Q_Dr for a motor and Q_LP = Q_HP + Q_Dr
for a pump (mass / rho0), so ``eta_v_drain`` = 1 - Q_Dr / Q_th (pump) or
Q_th / (Q_th + Q_Dr) (motor) is the same eta_v up to the compressibility of the port flows
(a consistency check). Works on floats, numpy arrays and CasADi SX.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

MODES = ("pump", "motor")


def _abs(x):
    """|x| of a CasADi expression or of floats / numpy arrays."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return ca.fabs(x)
    return np.abs(x)


def _mode(mode):
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    return mode


def theoretical_flow(V_g, w):
    """Q_th = V_g |w| / (2 pi) (m^3/s)."""
    return V_g * _abs(w) / (2 * math.pi)


def theoretical_torque(V_g, dp):
    """M_th = V_g |dp| / (2 pi) (N m)."""
    return V_g * _abs(dp) / (2 * math.pi)


def eta_v(mode, Q_hp, w, V_g):
    """Volumetric efficiency: Q_HP / Q_th (pump), Q_th / Q_HP (motor)."""
    Q_th = theoretical_flow(V_g, w)
    return _abs(Q_hp) / Q_th if _mode(mode) == "pump" else Q_th / _abs(Q_hp)


def eta_v_drain(mode, Q_dr, w, V_g):
    """Volumetric efficiency from the drain alone: 1 - Q_Dr/Q_th (pump),
    Q_th / (Q_th + Q_Dr) (motor). Equal to ``eta_v`` at periodic steady state up to the
    compressibility of the port flows."""
    Q_th = theoretical_flow(V_g, w)
    return 1 - _abs(Q_dr) / Q_th if _mode(mode) == "pump" else Q_th / (Q_th + _abs(Q_dr))


def eta_hm(mode, M, dp, V_g):
    """Hydro-mechanical efficiency: M_th / |M| (pump), |M| / M_th (motor)."""
    M_th = theoretical_torque(V_g, dp)
    return M_th / _abs(M) if _mode(mode) == "pump" else _abs(M) / M_th


def eta_t(mode, Q_hp, M, w, dp):
    """Total efficiency: |dp| Q_HP / (|M| |w|) (pump), |M| |w| / (|dp| Q_HP) (motor)."""
    P_hyd = _abs(dp) * _abs(Q_hp)
    P_mech = _abs(M) * _abs(w)
    return P_hyd / P_mech if _mode(mode) == "pump" else P_mech / P_hyd


def efficiencies(mode, Q_hp, M, w, dp, V_g, Q_dr=None) -> dict:
    """All of them at once: {eta_v, eta_hm, eta_t[, eta_v_drain]} (see the module docstring)."""
    out = {"eta_v": eta_v(mode, Q_hp, w, V_g), "eta_hm": eta_hm(mode, M, dp, V_g),
           "eta_t": eta_t(mode, Q_hp, M, w, dp)}
    if Q_dr is not None:
        out["eta_v_drain"] = eta_v_drain(mode, Q_dr, w, V_g)
    return out


def window_mean(res, name, t0, t1):
    """Mean of a quantity over [t0, t1] from its quadrature ``name`` (an ``m.integral``):
    (I(t1) - I(t0)) / (t1 - t0), I interpolated linearly on the output grid (put t0 and t1 on
    the grid for exact values)."""
    I = res[name]
    return float((np.interp(t1, res.t, I) - np.interp(t0, res.t, I)) / (t1 - t0))
