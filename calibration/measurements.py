"""Measured operating points: the reader lives in ``hydrospice.analysis.measurements`` (the
one reader and validator, docs/measurements.md; calibration sits on top of analysis). This
module keeps the calibration's names importable from here."""
from hydrospice.analysis.measurements import *  # noqa: F401,F403
from hydrospice.analysis.measurements import (ALIASES, COLUMNS, ETA_RANGE,  # noqa: F401
                                              MeasurementError, MeasurementSet, Point, RowError,
                                              load_measurements, write_measurements)
