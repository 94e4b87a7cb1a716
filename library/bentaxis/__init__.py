"""Bent-axis axial piston unit (pump / motor), fluid part: the seed's section 1.1 and Fig. 1.

Components (one class per file topic, vectorised over the n_p pistons):

* ``bentaxis.ChamberSet`` / ``bentaxis.VariableChamberSet`` -- the n_p chambers: Eq. 12
  volumes, Eq. 1-2 pressure build-up, kinematic torque on the shaft (fixed / signal beta).
* ``bentaxis.ValvePlateTable`` / ``bentaxis.ValvePlateGeometry`` -- valve-plate timing, Eq. 3
  orifices between the port volumes and the chambers (tables from CAD / kidney geometry).
* ``bentaxis.PistonGap``, ``bentaxis.BallJointGap``, ``bentaxis.PlateGap`` -- laminar
  leakages Q_L-PC,i, Q_L-SC,i, Q_L-A/B to the case.
* ``bentaxis.PortMeter`` -- flow meter at the unit's ports (port flows, drain Q_Dr).

``efficiency`` holds the efficiency definitions (eta_v, eta_hm, eta_t) used by the outputs.
``geometry`` holds the default geometry of the reference unit (``SH7V55_GEOMETRY``) and the
bearing-series constants (``SKF_TAPERED_ROLLER``) that the components' parameters default to.
The assembled unit is the sub-netlist ``netlists/bentaxis_fluid_unit.yaml``.
"""
from .chambers import ChamberSet, VariableChamberSet  # noqa: F401
from .gaps import BallJointGap, PistonGap, PlateGap, PortMeter  # noqa: F401
from .valveplate import ValvePlateGeometry, ValvePlateTable  # noqa: F401
from . import efficiency, geometry  # noqa: F401
from .pistons import PistonSet  # noqa: F401
from .shaft import Shaft  # noqa: F401
from .block import CylinderBlock  # noqa: F401  (section 3, appendix A)
from .plate import ValvePlateFixed, ValvePlateVariable  # noqa: F401  (sections 5-6, app. C-D)
from .servo import ServoPiston  # noqa: F401  (section 5, Fig. 10)
