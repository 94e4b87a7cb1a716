"""Mechanical laws of 1D bodies and contacts: friction and end stops.

* Coulomb friction on a body, -f N sign(v) with the smooth sign tanh(v / v_s)
  (``coulomb_friction``; the seed's Eq. 18 and 19 for the pistons, the block's mixed
  friction f_(cb-vp) of section 7), and the friction torque that a Coulomb + viscous element
  takes from a shaft, T_c tanh(w / w_s) + c_v w (``friction_torque``: rotary friction
  couplings, lip seals on the shaft, the seed's M_ss of Eq. B7).
* End stops, two penalty contacts with different regularisations (their forces differ, so
  both are kept; pick by the behaviour wanted):
  ``end_stop_force`` has C1 compact corners (exactly zero force inside the free travel, the
  damping faded in over the first w of penetration): valve poppets and the servo piston of a
  variable unit (seed section 5, Fig. 10); ``penalty_stop_force`` is C-infinity
  (``hyperbolic_pos`` penetration and ``tanh_step`` damping gate over the length eps, a
  residual force c eps^2 / (4 |delta|) in free travel): ``mechanical.HardStop``.
"""
from __future__ import annotations

from .smoothing import hyperbolic_pos, smooth_pos, smooth_ramp, smooth_sign, tanh_step


def coulomb_friction(f, N, v, v_s):
    """Coulomb friction force (or moment) -f N sign(v) with the smooth sign of
    ``smooth_sign`` (tanh(v / v_s)); N >= 0 the normal load (seed Eq. 18, 19)."""
    return -f * N * smooth_sign(v, v_s)


def friction_torque(T_c, c_v, w, w_s):
    """Torque that a Coulomb + viscous friction element takes from a shaft turning at w
    (same sign as w: a loss for T w > 0): T = T_c tanh(w / w_s) + c_v w.

    The Coulomb law T_c sign(w) is set-valued at w = 0 (stiction); tanh(w / w_s) is exact to
    within T_c (1 - tanh(3)) = 0.5 % for |w| > 3 w_s, and below w_s the element acts like a
    stiff viscous damper of slope T_c / w_s (a body under a torque below T_c creeps instead
    of sticking). For a radial lip seal: a constant part T_c from the lip's radial load and a
    speed part c_v w from the shear of the film under the lip (e.g. Mueller & Nau, Fluid
    Sealing Technology, 1998, ch. 7: seal friction grows about linearly with the sliding
    speed in the hydrodynamic regime)."""
    return T_c * smooth_sign(w, w_s) + c_v * w


def end_stop_force(x, v, x_min, x_max, k_stop, c_stop, w):
    """Force (+x direction) of two smooth penalty end stops on a body at x with velocity v.

    Penetrations d0 = smooth_pos(x_min - x, w), d1 = smooth_pos(x - x_max, w) (C1, exactly zero
    inside [x_min, x_max]); each stop is a stiff spring k_stop with a damper c_stop that is
    faded in over the first w of penetration (C1 gate smooth_ramp(penetration / w)), so the
    force is continuous and there is no event:
        F = k_stop (d0 - d1) - c_stop v (g0 + g1).
    w is the corner width (a small fraction of the travel); the steady penetration under a
    load F is ~F / k_stop.
    """
    d0 = smooth_pos(x_min - x, w)
    d1 = smooth_pos(x - x_max, w)
    g0 = smooth_ramp((x_min - x) / w, 0.25)
    g1 = smooth_ramp((x - x_max) / w, 0.25)
    return k_stop * (d0 - d1) - c_stop * v * (g0 + g1)


def penalty_stop_force(x, v, x_min, x_max, c, d, eps):
    """Force (+x direction) of two C-infinity penalty end stops (Kelvin-Voigt contacts, as
    Amesim's and Modelica's elasto-gap stops) on a body at x with velocity v.

    With the penetrations delta_lo = x_min - x and delta_hi = x - x_max,
        F = [c p(delta_lo) - d v s(delta_lo)] - [c p(delta_hi) + d v s(delta_hi)],
    p = ``hyperbolic_pos`` (a smooth max(delta, 0) over eps: p(0) = eps/2, ~delta in contact,
    ~eps^2 / (4 |delta|) in free travel) and s = ``tanh_step`` (switches the damping on in
    contact). eps is a regularisation length, small against the expected penetration."""
    lo, hi = x_min - x, x - x_max
    F_lo = c * hyperbolic_pos(lo, eps) - d * v * tanh_step(lo, eps)
    F_hi = c * hyperbolic_pos(hi, eps) + d * v * tanh_step(hi, eps)
    return F_lo - F_hi
