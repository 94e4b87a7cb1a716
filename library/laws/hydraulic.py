"""Hydraulic laws: flow through orifices and laminar gaps, valve opening areas, volumetric
flows for reporting, and the gap effects of ``library/effects``.

* Orifice (the seed's Eq. 3, Simcenter Amesim's flow-number law, seed ref. [30]):
  ``orifice_mass_flow``, with the upstream density and viscosity (``upstream``) and the
  circular-equivalent diameter ``hydraulic_diameter``; written in mass form, where Eq. 3's
  density ratio rho / rho(0) is the conversion of the volumetric flow. The same law serves
  the valve plate's timing orifices A_A,i, A_B,i (Eq. 3 of Fig. 1) and every valve.
* Laminar (Hagen-Poiseuille) gaps, the leakages Q_L-A, Q_L-B, Q_L-PC,i, Q_L-SC,i of the
  seed's section 1.1 (constant film heights): ``laminar_mass_flow`` m = rho_u K / mu_u dp
  and its inverse ``laminar_pressure_drop``, with the geometric factors K = G mu of a
  concentric annulus (``annular_gap_K``), a pipe (``poiseuille_pipe_K``), a flat radial
  land (``radial_land_K``) and a spherical land (``spherical_land_K``).
* Valve bodies: the static opening characteristic of pressure-operated valves
  (``pressure_opening_area``) and the flow area of a conical poppet (``poppet_flow_area``).
* Volumetric flows for outputs: mass flow over the fluid's reference density rho0 when it
  has one (``reference_density``, ``volumetric_flow``). The pressure build-up (Eq. 1) and
  the equation of state (Eq. 2) are not here: they are the volumes' d(rho V)/dt balance and
  the media of ``library/fluid`` (rho(p), bulk(p), mu(p)).
* Gap effects (candidates of ``analysis/diagnose``): elastically opening gaps
  (``elastic_gap_leakage_factor``), throttling heat (``throttling_temperature_rise``) and
  the viscosity it lowers (``heated_viscosity_factor``).
"""
from __future__ import annotations

import math

import casadi as ca

from .smoothing import VALVE_RAMP_SMOOTHING, smooth_ramp, tanhc

#: area below which hydraulic_diameter is evaluated at this floor (derivative-safe sqrt)
_AREA_FLOOR = 1e-30


def upstream(dp, value_a, value_b):
    """The value on the upstream side of a flow element: a if p_a >= p_b else b."""
    return ca.if_else(dp >= 0, value_a, value_b)


def hydraulic_diameter(A):
    """d_h = sqrt(4 A / pi) of a circular-equivalent opening.

    The square root is taken of max(A, 1e-30 m^2), so that its derivative stays finite when
    the area is a function of the state (valve-plate timing, spools) and passes through 0:
    sqrt'(0) = inf would give 0 * inf = NaN in the Jacobian of ``orifice_mass_flow``, whose
    flow carries the factor max(A, 0) and so stays exactly 0 at A = 0."""
    return ca.sqrt(4 * ca.fmax(A, _AREA_FLOOR) / math.pi)


def orifice_mass_flow(fluid, p_a, p_b, A, Cq_max, lambda_crit):
    """Mass flow a -> b through an orifice, flow-number law of the seed's Eq. (3).

    Q = Cq_max * tanh(2 lambda / lambda_crit) * A * sqrt(2 |dp| / rho),
    lambda = d_h * sqrt(2 |dp| / rho) / nu, evaluated with the upstream density and
    viscosity (Simcenter Amesim's formulation, seed ref. [30]). In mass form m = rho_u * Q, the
    density ratio rho/rho(0) of Eq. 3 is the conversion of the volumetric flow.

    Written without sqrt(|dp|) as a factor so that the flow and its derivative are finite at
    dp = 0 (where the law is laminar, m ~ dp):
        s = sqrt(2|dp|/rho_u),  a = 2 d_h / (nu_u lambda_crit),
        m = rho_u Cq A sign(dp) s tanh(a s) = 2 Cq A a dp * tanhc((a s)^2).
    """
    dp = p_a - p_b
    rho_u = upstream(dp, fluid.rho(p_a), fluid.rho(p_b))
    mu_u = upstream(dp, fluid.mu(p_a), fluid.mu(p_b))
    nu_u = mu_u / rho_u
    a = 2 * hydraulic_diameter(A) / (nu_u * lambda_crit)
    z2 = a * a * 2 * ca.fabs(dp) / rho_u
    return 2 * Cq_max * ca.fmax(A, 0) * a * dp * tanhc(z2)


# ----------------------------------------------------------------------------- laminar flow
def laminar_mass_flow(fluid, p_a, p_b, conductance_times_mu):
    """Laminar (Hagen-Poiseuille type) gap flow a -> b: m = rho_u * (K / mu_u) * (p_a - p_b).

    ``conductance_times_mu`` is the geometric factor K = G * mu (m^3), e.g. pi D h^3 / (12 L)
    for a concentric annular gap or k h^3 / 12 for a plate gap, so that the law is written once
    and the viscosity comes from the fluid model (upstream side, like the orifice).
    """
    dp = p_a - p_b
    rho_u = upstream(dp, fluid.rho(p_a), fluid.rho(p_b))
    mu_u = upstream(dp, fluid.mu(p_a), fluid.mu(p_b))
    return rho_u * conductance_times_mu / mu_u * dp


def laminar_pressure_drop(fluid, p_a, p_b, mdot, conductance_times_mu):
    """Inverse of ``laminar_mass_flow``: the pressure drop p_a - p_b that drives the mass flow
    mdot (a -> b) through a laminar element of geometric factor K:
    dp = mu_u mdot / (rho_u K), upstream properties chosen by the sign of mdot (a if mdot >= 0).
    Used where the flow is a state (pipe with inertance) and friction is a pressure loss."""
    rho_u = upstream(mdot, fluid.rho(p_a), fluid.rho(p_b))
    mu_u = upstream(mdot, fluid.mu(p_a), fluid.mu(p_b))
    return mu_u * mdot / (rho_u * conductance_times_mu)


def annular_gap_K(D, h, L):
    """Geometric factor of a concentric annular gap of diameter D, height h, length L:
    Q = K dp / mu with K = pi D h^3 / (12 L) (parallel-plate approximation, h << D)."""
    return math.pi * D * h ** 3 / (12 * L)


def poiseuille_pipe_K(d, L):
    """Geometric factor of a circular pipe of diameter d and length L in laminar flow:
    Hagen-Poiseuille Q = K dp / mu with K = pi d^4 / (128 L) (fully developed flow), i.e. the
    friction resistance R = 128 mu L / (pi d^4)."""
    return math.pi * d ** 4 / (128 * L)


def radial_land_K(r_in, r_out, h, span=2 * math.pi):
    """Geometric factor K (Q = K dp / mu) of a flat radial sealing land of constant height h
    from radius r_in to r_out over the angular span ``span`` (rad): radial Poiseuille flow,
    q_r = -(h^3 / 12 mu) dp/dr on the circumference span r, integrated:
        K = span h^3 / (12 ln(r_out / r_in))   (= pi h^3 / (6 ln(r_out/r_in)) for a full ring).
    Linear pressure trend across the land is NOT assumed (the exact logarithmic one is)."""
    return span * h ** 3 / (12 * ca.log(r_out / r_in))


def spherical_land_K(theta_in, theta_out, h, span=2 * math.pi):
    """Geometric factor K of a spherical gap of constant height h between polar angles
    theta_in < theta_out (measured from the sphere's axis) over the azimuthal span ``span``:
    q = -(h^3 / 12 mu) dp/ds on the circumference span R sin(theta), ds = R d theta, so
        dp/dtheta = -12 mu Q / (span h^3 sin theta),
        K = span h^3 / (12 ln(tan(theta_out/2) / tan(theta_in/2))).
    Independent of the sphere radius; tends to ``radial_land_K`` with r = R theta for a large
    sphere (ball joints, spherical valve plates)."""
    return span * h ** 3 / (12 * ca.log(ca.tan(theta_out / 2) / ca.tan(theta_in / 2)))


# ----------------------------------------------------------------------------- valve bodies
def pressure_opening_area(dp, p_crack, dp_band, A_max, A_leak, e=VALVE_RAMP_SMOOTHING):
    """Opening area of a directly pressure-operated valve (relief, check): static characteristic.

    A(dp) = A_leak + (A_max - A_leak) * smooth_ramp((dp - p_crack) / dp_band, e):
    the leakage area A_leak up to the cracking pressure p_crack, linear opening over the
    pressure band dp_band, fully open (A_max) beyond p_crack + dp_band; C1 corners of relative
    width e (Simcenter Amesim's relief and check valve submodels use the same linear
    characteristic with a hysteresis-free ramp).
    """
    return A_leak + (A_max - A_leak) * smooth_ramp((dp - p_crack) / dp_band, e)


def poppet_flow_area(d_seat, x, half_angle):
    """Flow area of a conical poppet of lift x on a sharp-edged seat of diameter d_seat:
    A = pi d_seat x sin(half_angle), the first-order term of the frustum area
    pi x sin(a) (d_seat - x sin(a) cos(a)) (valid for x << d_seat; e.g. Merritt, Hydraulic
    Control Systems, 1967, ch. 3; Manring, Hydraulic Control Systems, 2005, ch. 4)."""
    return math.pi * d_seat * x * ca.sin(half_angle)


# ----------------------------------------------------------------------------- reporting
def reference_density(fluid):
    """The fluid's reference density rho0 when it has one (for reporting volumetric flows at
    reference conditions), else None."""
    try:
        return fluid.rho0
    except AttributeError:
        return None


def volumetric_flow(fluid, mdot, rho_local):
    """Volumetric flow for outputs: mdot / rho0 if the fluid has a reference density, else
    mdot / rho_local (the density where the flow is reported)."""
    rho0 = reference_density(fluid)
    return mdot / (rho_local if rho0 is None else rho0)


# ----------------------------------------------------------------------------- gap effects
def elastic_gap_leakage_factor(k, dp):
    """Extra leakage of a laminar gap whose height grows elastically with the pressure across
    it, h = h0 (1 + k dp) (k in 1/Pa, dp >= 0): Q ~ h^3 dp, so the leakage is that of the
    rigid gap times (1 + k dp)^3, and the extra part is the rigid leakage times
    (1 + k dp)^3 - 1 (returned; dp is floored at 0: a gap that closes is not modelled)."""
    x = k * ca.fmax(dp, 0)
    return x * (3 + x * (3 + x))


def throttling_temperature_rise(dp, rho, c_p):
    """Adiabatic temperature rise of a liquid throttled by dp (isenthalpic, incompressible,
    thermal expansion neglected): dT = dp / (rho c_p)."""
    return dp / (rho * c_p)


def heated_viscosity_factor(alpha, dT):
    """mu0 / mu(T) for the exponential viscosity-temperature law mu = mu0 exp(-alpha dT)
    (Reynolds' law; alpha ~ 0.02-0.04 1/K for mineral oils near 40-60 degC)."""
    return ca.exp(alpha * dT)


# ------------------------------------------------------------------ viscosity
_T40, _T100 = 313.15, 373.15          # K: the two ASTM D341 reference temperatures


def walther_viscosity(nu40, nu100, T):
    """Kinematic viscosity (m^2/s) at temperature T (K) from the viscosities at 40 and 100
    degC (m^2/s): Walther's equation, ASTM D341, log10 log10(nu_cSt + 0.7) = A - B log10 T.
    Symbolic (CasADi) or numeric arguments."""
    ll40 = ca.log10(ca.log10(nu40 * 1e6 + 0.7))
    ll100 = ca.log10(ca.log10(nu100 * 1e6 + 0.7))
    B = (ll40 - ll100) / (math.log10(_T100) - math.log10(_T40))
    A = ll40 + B * math.log10(_T40)
    loglog = A - B * ca.log10(T)
    ln10 = math.log(10.0)
    return (ca.exp(ln10 * ca.exp(ln10 * loglog)) - 0.7) * 1e-6

