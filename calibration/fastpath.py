"""The fast paths moved to ``hydrospice.analysis.fastpath`` (the analyses use them too);
these names stay importable from here for the calibration's modules."""
from hydrospice.analysis.fastpath import (AlgebraicSolver, OutputEvaluator,  # noqa: F401
                                          ParameterStructure, classify)

__all__ = ["AlgebraicSolver", "OutputEvaluator", "ParameterStructure", "classify"]
