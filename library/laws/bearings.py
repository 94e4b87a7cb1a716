"""Rolling bearings of the shaft (the seed's section 4 and appendix B, Eq. B5-B7).

The seed's unit carries its shaft on two tapered roller bearings in O or X arrangement;
their radial loads F_Ckr (Eq. B6) and the axial load K_a (Eq. B5) come from the shaft's
equilibrium (``bentaxis.Shaft``). Here, per the SKF catalogue (the seed's ref. [42]):

* the axial loads of an adjusted pair under K_a (``tapered_pair_axial_loads``);
* the rolling and sliding frictional moments of the SKF model (``skf_tapered_friction_moments``:
  M_rr, M_sl of Eq. B7, f_roll the seed's calibrated rolling-friction factor);
* the equivalent dynamic load and the basic rating life L10 (ISO 281:
  ``bearing_equivalent_load``, ``bearing_L10``);
* the bearing loads of a fluid-only unit model from the piston forces
  (``bent_axis_bearing_loads``, for ``effects.BearingFriction``).
"""
from __future__ import annotations

import math

import casadi as ca


def skf_tapered_friction_moments(F_r, F_a, Y, d_m, nu, n_rpm, f_roll, mu_sl, R1, R2, S1, S2):
    """Rolling and sliding frictional moments of a tapered roller bearing, the SKF model
    (SKF, "Rolling bearings" catalogue, PUB BU/P1 17000 EN (2018), section "Friction: the
    SKF model for calculating the frictional moment", tables of G_rr and G_sl for radial
    bearings; the seed's ref. [42]). In SKF's units (d_m mm, F N, nu mm^2/s, n r/min, N mm):

        G_rr = R1 d_m^2.38 (F_r + R2 Y F_a)^0.31,   M_rr = f_roll G_rr (nu |n|)^0.6
        G_sl = S1 d_m^0.82 (F_r + S2 Y F_a),        M_sl = mu_sl G_sl

    f_roll stands for SKF's product of the inlet-shear-heating and kinematic-replenishment
    reduction factors phi_ish phi_rs (<= 1; the seed's calibrated "rolling friction
    coefficient"), mu_sl the sliding friction coefficient (SKF: 0.002 for tapered roller
    bearings in full-film lubrication, up to ~0.15 in boundary lubrication); R1, R2, S1, S2
    the geometry constants of the bearing series (SKF table; R2 ~ 10.9, S2 ~ 2 for tapered
    roller bearings). Inputs here are SI (m, N, m^2/s, r/min); returns (M_rr, M_sl) in N m,
    magnitudes (the caller gives them the sign that opposes the rotation). The load
    F_r + R2 Y F_a is floored at 1e-9 N for the derivative of its power 0.31."""
    dm = d_m * 1e3
    load_rr = ca.fmax(F_r + R2 * Y * F_a, 1e-9)
    G_rr = R1 * dm ** 2.38 * load_rr ** 0.31
    M_rr = f_roll * G_rr * (ca.fmax(nu * 1e6 * ca.fabs(n_rpm), 1e-12)) ** 0.6
    G_sl = S1 * dm ** 0.82 * (F_r + S2 * Y * F_a)
    return M_rr * 1e-3, mu_sl * G_sl * 1e-3


def tapered_pair_axial_loads(F_r_pos, F_r_neg, K_a, Y):
    """Axial loads of two single-row tapered roller bearings adjusted against each other
    (O or X arrangement) under the external axial force K_a (SKF catalogue, "Tapered roller
    bearings: determining the axial force for single bearings", cases 1a-1c / 2a-2c, zero
    operating clearance): each bearing carries at least its induced axial force
    F_ind = 0.5 F_r / Y, and F_a,pos - F_a,neg = K_a, so

        F_a,pos = max(F_ind,pos, F_ind,neg + K_a),   F_a,neg = max(F_ind,neg, F_ind,pos - K_a).

    'pos' is the bearing that takes K_a > 0, 'neg' the other one. Returns (F_a,pos, F_a,neg)."""
    ind_p = 0.5 * F_r_pos / Y
    ind_n = 0.5 * F_r_neg / Y
    return ca.fmax(ind_p, ind_n + K_a), ca.fmax(ind_n, ind_p - K_a)


def bearing_equivalent_load(F_r, F_a, X, Y, e):
    """Equivalent dynamic bearing load (ISO 281; SKF): P = F_r for F_a / F_r <= e,
    P = X F_r + Y F_a beyond (tapered roller bearings: X = 0.4, Y and e from the product
    table)."""
    return ca.if_else(F_a > e * F_r, X * F_r + Y * F_a, F_r)


def bearing_L10(C, P, p=10.0 / 3.0):
    """Basic rating life L10 = (C / P)^p in millions of revolutions (ISO 281; p = 10/3 for
    roller bearings, 3 for ball bearings); P floored at 1e-9 N."""
    return (C / ca.fmax(P, 1e-9)) ** p


def bent_axis_bearing_loads(dp, n_p, D_pi, beta):
    """Shaft bearing loads of a bent-axis unit from the piston forces: about n_p / 2 pistons
    are on the high-pressure side, each pushing with dp A_pi along its axis (inclined by beta
    to the shaft), so the flange takes F = n_p/2 |dp| A_pi, of which F cos(beta) is axial and
    F sin(beta) radial. Returns (F_r, F_a) in N (the detailed version is ``bentaxis.Shaft``)."""
    F = 0.5 * n_p * ca.fabs(dp) * math.pi / 4 * D_pi ** 2
    return F * ca.sin(beta), F * ca.cos(beta)
