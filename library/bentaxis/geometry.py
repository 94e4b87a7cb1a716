"""Default geometry of the reference unit, in one record.

Every bent-axis component (and every loss effect of ``library/effects`` that needs the
unit's geometry) takes the defaults of its geometric parameters from ``SH7V55_GEOMETRY``,
and the shaft and the bearing-friction effect take their bearing-series constants from
``SKF_TAPERED_ROLLER``, so that a default written once is the same in every component: the
pitch radius of the ball joints, of the bores, of the valve-plate ports and of the pistons'
path are one number, and so are the sealing face of the block and of the valve plate.

The defaults describe the SH7V55-like 61 cm^3/rev unit of the seed (section 7.1, Fig. 13)
with the values of benchmark B1 (shared/benchmarks/B1-bent-axis-fluid.yaml). A netlist
overrides them per component (``netlists/sh7v55_unit.yaml`` gives every value with its
source); changing a value here changes the default of every component that reads it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class BentAxisGeometry:
    """Geometry of a bent-axis unit shared by its components (SI units)."""
    n_p: int               # number of pistons
    D_pi: float            # piston diameter (= bore diameter of the block), m
    R_A: float             # pitch radius of the ball joints on the shaft flange (Eq. 10), m;
    #                        also the default pitch radius of the bores, of the valve-plate
    #                        ports and of the pistons' path (Eq. 20)
    beta_max: float        # bent-axis angle at full displacement (magnitude), rad
    V_dead: float          # chamber volume at inner dead centre, m^3
    L_OM: float            # pivot centre O -> block front face along z', m
    L_cb: float            # block length, m
    R_1: float             # sealing face block / valve plate: inner land, inner radius, m
    R_2: float             # inner land outer radius = kidney band inner radius, m
    R_3: float             # kidney band outer radius = outer land inner radius, m
    R_4: float             # outer land, outer radius, m
    R_sph: float           # radius of the spherical sealing face, m
    h_CV: float            # block / valve-plate film height, m

    @property
    def L_vp(self) -> float:
        """z' of the block / valve-plate contact point on the axis: L_OM + L_cb."""
        return self.L_OM + self.L_cb


@dataclass(frozen=True)
class TaperedRollerSeries:
    """Constants of a tapered roller bearing series (SKF catalogue, PUB BU/P1 17000 EN,
    the seed's ref. [42]): SKF friction model geometry constants and the load factors of the
    equivalent dynamic load (ISO 281)."""
    R1: float              # SKF rolling-friction geometry constant
    R2: float
    S1: float              # SKF sliding-friction geometry constant
    S2: float
    X: float               # radial factor for F_a / F_r > e
    Y: float               # axial factor for F_a / F_r > e (also of the induced axial force)
    e: float               # limit of F_a / F_r


#: The SH7V55-like reference unit (seed section 7.1: 7 pistons, 61 cm^3/rev at 25 deg).
SH7V55_GEOMETRY = BentAxisGeometry(
    n_p=7,                          # seed / B1: 7 pistons
    D_pi=0.020,                     # B1: piston diameter 20 mm
    R_A=0.0328,                     # B1: pitch radius 32.8 mm
    beta_max=math.radians(25.0),    # seed Fig. 13 / B1: V_g = 60.97 cm^3/rev
    V_dead=5e-6,                    # B1: 5 cm^3 at inner dead centre
    L_OM=0.030,                     # design: plane of the bore mouths (sh7v55_unit.yaml)
    L_cb=0.070,                     # design: block length (sh7v55_unit.yaml)
    R_1=0.021,                      # design: sealing lands around a kidney band spanning
    R_2=0.0235,                     #   the pitch circle R_A (ports of 9 mm width between
    R_3=0.0325,                     #   R_2 and R_3), 2.5 mm lands
    R_4=0.035,
    R_sph=0.100,                    # design: spherical face, R_sph = L_OM + L_cb (centre at O)
    h_CV=20e-6,                     # B1: block / valve-plate film 20 um
)

#: Tapered roller bearings of the e = 0.37 series (SKF tables for 320xx / 322xx).
SKF_TAPERED_ROLLER = TaperedRollerSeries(
    R1=1.76e-6, R2=10.9,            # SKF friction model, tapered roller bearings
    S1=0.017, S2=2.0,
    X=0.4, Y=1.6, e=0.37,           # SKF: Y = 0.4 cot(alpha), e = 1.5 tan(alpha), alpha ~ 14 deg
)
