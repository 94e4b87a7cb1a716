"""Smooth (and guarded) replacements of the non-smooth functions the laws need.

Every law of the library that would contain |x|, max(x, 0), sign(x), a clamp or a division
by a quantity that may vanish writes it with one of these, so that residuals and their exact
Jacobians stay finite and the Newton iterations of the algebraic loops never meet a kink.
Two families, chosen per use and not interchangeable (their values differ):

* compact corners, C1, exact outside the corner: ``smooth_pos`` (cubic Hermite blend of
  max(z, 0) over [0, w]), ``smooth_ramp`` (clamp to [0, 1]), ``smooth_min`` /
  ``smooth_max``, ``smooth_saturation`` (quadratic corner of min(z, z_max)); used where the
  characteristic must be exact away from the corner (valve openings, valve-plate timing,
  end stops, the contact point H_2 of the seed's appendix A.1);
* C-infinity everywhere, never exact: ``smooth_abs`` sqrt(x^2 + eps^2) and the row norm
  ``smooth_norm_rows`` (the normal loads of the Coulomb laws, seed Eq. 18, 19, 35, B6),
  ``smooth_sign`` tanh(v / v_s) (Coulomb friction, Eq. 18, 19, 35, B7), ``hyperbolic_pos``
  (x + sqrt(x^2 + eps^2)) / 2 and ``tanh_step`` (the penalty contact of
  ``mechanical.HardStop``), ``smooth_floor`` (the same hyperbola written without
  cancellation, the cavitation floor of ``fluid.MineralOil``) and ``softplus``.

``tanhc`` is tanh(z)/z as a function of z^2 (the laminar limit of the seed's Eq. 3 orifice
law); ``safe_div`` is a / b with 0 where |b| is below a threshold (ratios reported as
outputs: points of application, balancing factors, efficiencies).
"""
from __future__ import annotations

import casadi as ca

_TANHC_SWITCH = 1e-8

#: relative width of the rounded corners of ``smooth_ramp`` used by pressure-opened valves
VALVE_RAMP_SMOOTHING = 0.05


def tanhc(z2):
    """tanh(z)/z as a function of z**2, smooth (and finite in AD) at z = 0."""
    z = ca.sqrt(ca.fmax(z2, _TANHC_SWITCH))
    return ca.if_else(z2 < _TANHC_SWITCH, 1 - z2 / 3, ca.tanh(z) / z)


# ----------------------------------------------------------------------------- C1 corners
def smooth_pos(z, w):
    """C1 positive part max(z, 0) with a rounded corner of width w > 0.

    Exactly 0 for z <= 0 and exactly z for z >= w; between, the cubic z^2 (2w - z) / w^2
    (the Hermite blend with value and slope matching at both ends). Monotone and <= max(z, 0),
    so it neither shifts nor overshoots the characteristic outside the corner.
    """
    zc = ca.fmin(ca.fmax(z, 0), w)
    return ca.if_else(z >= w, z, zc * zc * (2 * w - zc) / (w * w))


def smooth_ramp(z, e=VALVE_RAMP_SMOOTHING):
    """C1 clamp of z to [0, 1] with rounded corners of width e (0 < e < 1/2).

    Exactly 0 for z <= 0, exactly z on [e, 1 - e], exactly 1 for z >= 1; built from
    ``smooth_pos`` at both corners (1 - smooth_pos(1 - z, e) at the upper one).
    """
    return ca.if_else(z <= 0.5, smooth_pos(z, e), 1 - smooth_pos(1 - z, e))


def smooth_min(a, b, w):
    """C1 min(a, b): exact when |a - b| >= w, rounded (by at most 0.15 w) in between."""
    return a - smooth_pos(a - b, w)


def smooth_max(a, b, w):
    """C1 max(a, b), the mirror image of ``smooth_min``."""
    return a + smooth_pos(b - a, w)


def smooth_saturation(z, z_max, w):
    """C1 min(z, z_max) with a quadratic corner of half-width w > 0: exactly z for
    z <= z_max - w, exactly z_max for z >= z_max + w, z - (z - z_max + w)^2 / (4 w) between
    (value and slope continuous at both ends). Used to keep the block / valve-plate contact
    point H_2 on the contact disc (appendix A.1). (Not ``smooth_min``: a symmetric corner
    about z_max, where ``smooth_min`` rounds only below it.)"""
    d = z - (z_max - w)
    return ca.if_else(d <= 0, z, ca.if_else(d >= 2 * w, z_max, z - d * d / (4 * w)))


# ----------------------------------------------------------------------------- C-infinity
def smooth_abs(x, eps):
    """C-infinity |x|: sqrt(x^2 + eps^2), eps > 0 (same unit as x). Over-estimates |x| by at
    most eps (at x = 0); used for the magnitudes that multiply friction coefficients, so that
    the Newton iteration of the friction loops never meets the kink of |x| at 0."""
    return ca.sqrt(x * x + eps * eps)


def smooth_norm_rows(M, eps):
    """Row-wise C-infinity Euclidean norm of an (n, k) matrix: sqrt(sum_j M_ij^2 + eps^2),
    (n, 1); over-estimates the norm by at most eps (``smooth_abs`` of a vector)."""
    return ca.sqrt(ca.sum2(M * M) + eps * eps)


def smooth_sign(v, v_s):
    """C-infinity sign(v): tanh(v / v_s), v_s > 0 the velocity (or speed) scale of the
    transition (|error| < 0.036 for |v| > 2 v_s, < 1e-3 beyond 4 v_s). The Coulomb friction
    laws of the pistons and bearings use it instead of a discontinuous sign (no events, a
    smooth Jacobian for the algebraic loops); below v_s the friction fades to zero."""
    return ca.tanh(v / v_s)


def hyperbolic_pos(x, eps):
    """C-infinity max(x, 0) over the length eps: (x + sqrt(x^2 + eps^2)) / 2, i.e.
    (x + ``smooth_abs``(x, eps)) / 2. Equal to eps/2 at x = 0, x + eps^2/(4x) + ... for
    x >> eps and eps^2 / (4 |x|) for x << -eps (evaluated as written: for x << -eps the
    cancellation leaves it accurate to ~1e-16 x^2 / eps^2 relative; ``smooth_floor`` is the
    cancellation-free form, with eps = 2 p_min)."""
    return 0.5 * (x + smooth_abs(x, eps))


def tanh_step(x, eps):
    """C-infinity unit step over the length eps: (1 + tanh(x / eps)) / 2 =
    (1 + ``smooth_sign``(x, eps)) / 2."""
    return 0.5 * (1 + smooth_sign(x, eps))


def smooth_floor(p, p_min):
    """Smooth max(p, 0): p_min * h(p/p_min), h(z) = (z + sqrt(z^2 + 4))/2 (the hyperbola of
    ``hyperbolic_pos`` with eps = 2 p_min).

    Strictly increasing, positive for all p, equal to p_min at p = 0, to p + p_min^2/p for
    p >> p_min and to p_min^2/|p| for p << -p_min. Written in its two algebraically equal
    forms (no cancellation on either side), so it is accurate and C-infinity everywhere.
    Returns (p_g, q) with q = sqrt(p^2 + 4 p_min^2), so that d p_g/dp = p_g / q.
    """
    q = ca.sqrt(p * p + 4 * p_min * p_min)
    pg = ca.if_else(p >= 0, (p + q) / 2, 2 * p_min * p_min / (q - p))
    return pg, q


def softplus(z):
    """log(1 + exp(z)) without overflow for any z (smooth)."""
    return ca.fmax(z, 0) + ca.log1p(ca.exp(-ca.fabs(z)))


# ----------------------------------------------------------------------------- guarded division
def safe_div(a, b, eps=1e-9):
    """a / b, 0 where |b| <= eps (the division itself never sees |b| <= eps, so its
    derivative stays finite)."""
    return ca.if_else(ca.fabs(b) > eps, a / ca.if_else(ca.fabs(b) > eps, b, 1.0), 0.0)
