"""Mineral hydraulic oil with entrained air: pressure-dependent density, bulk modulus and
viscosity, with a cavitation floor (defaults: an ISO VG 46 HM/HLP oil).

All laws are CasADi SX expressions of the pressure ``p`` (element-wise on SX columns) and
of the medium's parameter symbols, so every property can be calibrated. The temperature
``T`` is a parameter: the fluid is isothermal.

Equation of state (the seed's Eq. 2)
------------------------------------
Hydraulic volumes conserve mass, d(rho V)/dt = sum m, so only ``rho(p)`` decides the mass
balance; ``bulk(p)`` is *defined* as the one implied by it, B = rho / (d rho/dp), written
analytically below (checked against finite differences in ``tests/test_fluid.py``).

Liquid. Tangent bulk modulus linear in pressure (Murnaghan law)

    B_l(p) = B0 + K1 (p - p_ref),

integrated exactly from d rho/dp = rho / B_l:

    rho_l(p, T) = rho_l(p_ref, T) * ((B0 + K1 (p - p_ref)) / B0) ** (1 / K1),

with the thermal expansion at p_ref (constant volumetric coefficient alpha_T, V linear in T)

    rho_l(p_ref, T) = rho_ref / (1 + alpha_T (T - T_ref)).

Entrained (undissolved) air: an isothermal ideal gas, R_air = 287.05 J/(kg K), of mass
fraction c fixed by the free-air volume fraction ``x_air`` at pressure ``p_air`` and T:

    c = x rho_a / (x rho_a + (1 - x) rho_l(p_air)),   rho_a = p_air / (R_air T).

Mixture (homogeneous, no slip, no dissolution kinetics):

    v(p) = (1 - c) / rho_l(p_g) + c R_air T / p_g,   rho = 1 / v,

where p_g = p_min * h(p / p_min), h(z) = (z + sqrt(z^2 + 4)) / 2, is a smooth max(p, 0)
(``laws.smooth_floor``):
p_g = p (to ~p_min^2/p, 0.1 Pa at 1 bar) for p >> p_min, p_g(0) = p_min, and
p_g -> p_min^2 / |p| > 0 as p -> -inf. Hence:

* rho is C-infinity and strictly increasing on the whole real line, with rho -> 0 as
  p -> -inf: every density (every chamber mass / volume) has exactly one pressure. This is
  the cavitation floor: an expanding closed chamber does not need p << 0, its pressure
  stays near zero (defaults: +2 Pa for a 2x, -0.9 kPa for a 10x, -10 kPa for a 100x
  expansion from 1 bar) and all properties stay finite. (A floor max(p, p_min) held at p_min would make rho flat
  below p_min, leaving no solution for a chamber expanded beyond rho(p_min) and an
  unbounded B there.)
* the liquid is never put under tension (it sees p_g > 0), so B0 + K1 (p_g - p_ref) > 0.
* the effective modulus is that of Wood's mixture rule,
  B = -v / (dv/dp) = v q / (p_g v_l / B_l + v_g),  q = sqrt(p^2 + 4 p_min^2),
  i.e. 1/B = (phi_l / B_l + phi_g / p) for p >> p_min (phi = volume fractions), ~ p_atm/x
  near atmosphere (9.5e7 Pa at 1 atm with the defaults), ~ B_l above ~50 bar, and
  ~ sqrt(p^2 + 4 p_min^2) (>= 2 p_min) in the cavitating range.

``rho_ref`` is the degassed liquid; the mixture density at p_air is lower by the factor
(1 - x_air). ``rho0`` (attribute, used e.g. by ``hydraulic.Orifice`` to report volumetric
flow) is the liquid density at p_ref and the operating temperature T.

Viscosity
---------
Kinematic viscosity of the liquid at p_ref by the Walther (ASTM D341, Ubbelohde-Walther)
equation through the two data-sheet points nu40 (40 C) and nu100 (100 C):

    log10 log10(nu_cSt + 0.7) = A - B log10(T / K),

A and B computed symbolically from nu40, nu100 (ca.log10), valid for nu >= 2 cSt (the
D341 low-viscosity correction terms are negligible there), times the liquid density at p_ref
for the dynamic viscosity, times the Barus pressure factor:

    mu(p) = nu_W(T) rho_l(p_ref, T) exp(alpha (p_g - p_ref)).

The Barus exponent is softly capped at 20 (p ~ 1 GPa; error < 1e-8 below 500 bar) and
uses p_g, so mu is finite and positive for all p. ``mu/rho_l`` at p_ref equals nu40 / nu100
at T = 40 / 100 C; the mixture's ``nu = mu / rho`` is larger by the air, ~1/(1 - x_air).

Default values and sources (ISO VG 46 mineral oil, HM / HLP, VI ~ 100)
---------------------------------------------------------------------
* rho_ref = 870 kg/m^3 at 15 C, 1 atm: manufacturers' data sheets of ISO VG 46 HM/HLP
  oils give about 0.86-0.88 g/cm^3 at 15 C (ISO 12185 / ASTM D4052 density).
* alpha_T = 6.5e-4 1/K: volumetric thermal expansion of mineral oils 6.4-7e-4 1/K
  (ASTM D1250 / API tables; G. Totten, Handbook of Hydraulic Fluid Technology, 2nd ed.,
  CRC 2011, ch. on physical properties; H. Murrenhoff, Grundlagen der Fluidtechnik). Gives
  851 kg/m^3 at the default 50 C.
* B0 = 1.6e9 Pa, K1 = 10: tangent bulk modulus of mineral oil ~1.5-1.8 GPa at 40-50 C and
  low pressure (Totten; Gholizadeh, Burton & Schoenau, "Fluid bulk modulus: a literature
  survey", Int. J. Fluid Power 12(3), 2011). Hayward (1970, "How to estimate the bulk
  modulus of hydraulic fluids", Hydraulics & Pneumatics) found the secant modulus linear,
  K_s = K_s0 + m p with m ~ 5.6 for mineral oils; the tangent slope is then
  dB/dp ~ 2 m - 1 ~ 10. B0 is taken at the operating temperature (no B(T) law).
* nu40 = 46 cSt, nu100 = 6.8 cSt: ISO 3448 VG 46 midpoint (41.4-50.6 cSt at 40 C); for
  a VI ~ 100 oil, ISO 2909 / ASTM D2270 give ~6.8 cSt at 100 C (data sheets: 6.6-6.9).
* alpha = 2e-8 1/Pa: Barus pressure-viscosity coefficient of paraffinic/naphthenic mineral
  oils 1.5-3e-8 1/Pa near 40-50 C (B. Hamrock, S. Schmid, B. Jacobson, Fundamentals of
  Fluid Film Lubrication, NASA RP-1255, 1991; Totten).
* x_air = 1e-3 at p_air = 1.013e5 Pa: typical free-air content of a well-deaerated hydraulic
  circuit is 0.1-1 % by volume (Totten; Gholizadeh et al. 2011); 0.1 % is the lower end.
* p_min = 100 Pa: width of the gas-pressure floor, a numerical choice well below the
  air-release pressures (~0.1-0.3 bar abs.) and of the order of mineral-oil vapour pressures;
  smaller values pin the cavitating pressure closer to 0 but make the floor steeper.
* T = 323.15 K (50 C), T_ref = 288.15 K (15 C), p_ref = 1.013e5 Pa.
"""
from __future__ import annotations

import casadi as ca

from hydrospice.components import Medium, Param
from hydrospice.library.laws import smooth_floor, softplus, walther_viscosity
from hydrospice.ports.errors import ParameterError

#: specific gas constant of dry air, J/(kg K)
R_AIR = 287.05
#: soft cap on the Barus exponent alpha (p - p_ref), keeps mu finite for any p
BARUS_MAX_EXPONENT = 20.0


class MineralOil(Medium, type_name="fluid.MineralOil"):
    """Mineral oil (ISO VG 46 defaults) with entrained air and a cavitation floor.

    Liquid: tangent bulk modulus B0 + K1 (p - p_ref), integrated exactly for rho; thermal
    expansion alpha_T. Air: isothermal ideal gas of volume fraction x_air at p_air, pressure
    smoothly floored (smooth max(p, 0) of width p_min), so rho is C-infinity, increasing and
    positive for all p and rho -> 0 as p -> -inf. bulk = rho / (d rho/dp) exactly (Eq. 2).
    Viscosity: Walther/ASTM D341 through (40 C, nu40) and (100 C, nu100), Barus factor
    exp(alpha (p - p_ref)). See the module docstring for the theory and the sources.
    """
    T = Param("K", 323.15, "oil temperature (isothermal)", min=200.0, max=600.0)
    rho_ref = Param("kg/m^3", 870.0, "degassed liquid density at T_ref and p_ref", min=1.0)
    T_ref = Param("K", 288.15, "reference temperature of rho_ref", min=1.0)
    alpha_T = Param("1/K", 6.5e-4, "volumetric thermal expansion coefficient", min=0.0,
                    max=1e-2)
    p_ref = Param("Pa", 1.013e5, "reference pressure of rho_ref, B0 and the viscosity")
    B0 = Param("Pa", 1.6e9, "liquid tangent bulk modulus at p_ref", min=1e5)
    K1 = Param("1", 10.0, "pressure slope dB/dp of the liquid tangent bulk modulus",
               min=1e-3, max=100.0)
    nu40 = Param("m^2/s", 46e-6, "kinematic viscosity at 40 C, p_ref", min=2e-6)
    nu100 = Param("m^2/s", 6.8e-6, "kinematic viscosity at 100 C, p_ref", min=2e-6)
    alpha = Param("1/Pa", 2e-8, "Barus pressure-viscosity coefficient", min=0.0, max=1e-7)
    x_air = Param("1", 1e-3, "free (undissolved) air volume fraction at p_air and T",
                  min=0.0, max=0.5)
    p_air = Param("Pa", 1.013e5, "pressure at which x_air is given", min=1.0)
    p_min = Param("Pa", 100.0, "width of the smooth gas-pressure floor (cavitation)",
                  min=1e-3)

    def validate(self):
        v = self.values
        if not v["nu40"] > v["nu100"]:
            raise ParameterError(f"nu100 ({v['nu100']:g} m^2/s) must be below nu40 "
                                 f"({v['nu40']:g} m^2/s): viscosity falls with temperature",
                                 component=self.name, item="nu100")
        if not v["B0"] - v["K1"] * v["p_ref"] > 0:
            raise ParameterError("B0 - K1 p_ref must be positive (liquid modulus at p = 0)",
                                 component=self.name, item="p_ref")

    # ------------------------------------------------------------------ liquid
    def _rho_liquid_ref(self):
        """Degassed liquid density at p_ref and T."""
        return self.rho_ref / (1 + self.alpha_T * (self.T - self.T_ref))

    def _liquid(self, pg):
        """(rho_l, B_l) of the liquid at (floored) pressure pg."""
        B_l = self.B0 + self.K1 * (pg - self.p_ref)
        rho_l = self._rho_liquid_ref() * (B_l / self.B0) ** (1 / self.K1)
        return rho_l, B_l

    @property
    def rho0(self):
        """Liquid density at p_ref and the operating T (reference for volumetric flows)."""
        if "rho_ref" not in self.__dict__:      # not bound yet
            raise AttributeError("rho0")
        return self._rho_liquid_ref()

    def mass_fraction_air(self):
        """Mass fraction c of the entrained air (from x_air at p_air, T)."""
        x = self.x_air
        rho_a = self.p_air / (R_AIR * self.T)
        rho_l, _ = self._liquid(self.p_air)
        return x * rho_a / (x * rho_a + (1 - x) * rho_l)

    def _mixture(self, p):
        """(v, v_l, v_g, p_g, q, B_l): specific volumes of mixture, liquid and gas parts."""
        pg, q = smooth_floor(p, self.p_min)
        rho_l, B_l = self._liquid(pg)
        c = self.mass_fraction_air()
        v_l = (1 - c) / rho_l
        v_g = c * R_AIR * self.T / pg
        return v_l + v_g, v_l, v_g, pg, q, B_l

    # ------------------------------------------------------------------ Medium laws
    def rho_liquid(self, p):
        """Density of the degassed liquid (no air), with the same pressure floor."""
        pg, _ = smooth_floor(p, self.p_min)
        return self._liquid(pg)[0]

    def rho(self, p):
        v, *_ = self._mixture(p)
        return 1 / v

    def bulk(self, p):
        # B = rho / (d rho/dp) = -v / (dv/dp); dv/dp = -(v_l/B_l + v_g/p_g) * dp_g/dp,
        # dp_g/dp = p_g / q  ->  B = v q / (p_g v_l / B_l + v_g)
        v, v_l, v_g, pg, q, B_l = self._mixture(p)
        return v * q / (pg * v_l / B_l + v_g)

    def nu_walther(self):
        """Kinematic viscosity (m^2/s) of the liquid at p_ref and T, Walther / ASTM D341
        (``laws.walther_viscosity``)."""
        return walther_viscosity(self.nu40, self.nu100, self.T)

    def mu(self, p):
        pg, _ = smooth_floor(p, self.p_min)
        e = self.alpha * (pg - self.p_ref)
        e = BARUS_MAX_EXPONENT - softplus(BARUS_MAX_EXPONENT - e)   # smooth min(e, cap)
        return self.nu_walther() * self._rho_liquid_ref() * ca.exp(e)
