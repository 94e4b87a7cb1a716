"""The component library. Importing it registers every component type for netlists.

``laws`` is the one home of each physical law (a package by domain); the components are in
``fluid``, ``hydraulic``, ``mechanical``, ``signal``, ``bentaxis`` (the bent-axis unit, with
its default geometry in ``bentaxis.geometry``) and ``effects`` (candidate loss effects,
analysis/diagnose).
"""
from . import laws  # noqa: F401
from . import fluid, hydraulic, mechanical, signal  # noqa: F401  (registration order)
from . import bentaxis  # noqa: F401
from . import effects  # noqa: F401
