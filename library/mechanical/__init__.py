"""Mechanical components: rotary and translational 1D bodies, couplings, sources, grounds."""
from .electric_motor import InductionMotor  # noqa: F401
from .hardstop import HardStop  # noqa: F401
from .inertia import Inertia  # noqa: F401
from .mass import Mass  # noqa: F401
from .rod import RigidRod  # noqa: F401
from .rotary_elements import RotaryDamper, RotaryFriction, RotarySpring  # noqa: F401
from .rotary_sources import FixedRotary, SpeedSource, TorqueSource  # noqa: F401
from .translational import Damper, Fixed, ForceSource, Spring  # noqa: F401
