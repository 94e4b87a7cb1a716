"""Hydraulic components: volumes, orifices, gaps, sources, valves, pumps, cylinders, control
elements (pressure sensor, variable throttle, 3-way control valve)."""
from .orifice import Orifice  # noqa: F401
from .sources import FlowSource, PressureSource, Tank  # noqa: F401
from .volume import Volume  # noqa: F401
from .cylinder import Cylinder  # noqa: F401
from .gap import LaminarGap  # noqa: F401
from .manifold import Manifold  # noqa: F401
from .pipe import Pipe  # noqa: F401
from .pump import IdealPumpMotor  # noqa: F401
from .valves import CheckValve, ReliefValve, ReliefValveDynamic  # noqa: F401
from .control import ControlValve3Way, PressureSensor, VariableOrifice  # noqa: F401
from .meters import EfficiencyMeter  # noqa: F401
