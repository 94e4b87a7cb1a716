"""Calibration of unknown parameters (gap heights, friction coefficients) against measured
efficiencies (issue 7; the seed's section 7, Eq. 36-39).

* measurements: ``analysis.measurements``, the one reader (``.measurements`` re-exports it);
* :mod:`.problem` - calibration problems declared in YAML;
* :mod:`.rig` - the rig (``analysis.rig.Rig``) as a function (operating point, parameters) ->
  efficiencies, from fixed reference states; the fast paths are ``analysis.fastpath``;
* :mod:`.evaluate` - populations of parameter sets over operating points, in parallel, with
  the trajectory cache;
* :mod:`.optimize` - pymoo GA / NSGA-II by ask and tell, checkpoints, local refinement;
* :mod:`.levels` - first level (per point, lookup tables) and second level (one set);
* :mod:`.checkpoint` - the run's checkpoint (pickle and JSON sidecar), for ``--resume``;
* :mod:`.spread` - the parameters' spread and identifiability at the optimum;
* :mod:`.lookup` - first-level lookup tables over the operating point;
* :mod:`.report` - overlays, error tables, maps, convergence plots, JSON summary;
* :mod:`.executors` - ``analysis.parallel``'s executors with the problem's errors;
* :mod:`.synthetic` - synthetic measurements (``analysis.synthetic``) in the problem's terms.

Format and usage: docs/calibration.md and docs/measurements.md.
"""
from .measurements import (MeasurementError, MeasurementSet, Point, RowError,  # noqa: F401
                           load_measurements, write_measurements)
from .levels import run_problem
from .problem import CalibrationProblem, ProblemError, load_problem  # noqa: F401


def calibrate(problem, out=None, resume=False, scheduler=None, workers=None, progress=True):
    """Run a calibration problem (a path or a :class:`CalibrationProblem`); see
    :func:`hydrospice.calibration.levels.run_problem`."""
    if not isinstance(problem, CalibrationProblem):
        problem = load_problem(problem)
    return run_problem(problem, out=out, resume=resume, scheduler=scheduler, workers=workers,
                       progress=progress)
