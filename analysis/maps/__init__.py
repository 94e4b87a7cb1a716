"""Operating maps of a pump or motor on its test rig: speed x pressure x displacement.

A map runs the rig (``analysis.rig.Rig``: the rig netlist, its spec and the one definition
of an operating point's periodic steady state) at every point of a grid
(``analysis.grid.Grid``), in chains of warm-started points on any executor, checkpointed
(``maps.run``), and gathers the records into tables, datasets and files (``maps.result``).
Plots: ``analysis.map_plots``. The spec format: ``analysis.rigspec``.
"""
from ..grid import SEED_DISPLACEMENTS, SEED_DP_BAR, SEED_SPEEDS_RPM, Grid
from ..parallel import InlineExecutor, cores
from ..rig import Rig
from ..rigspec import MapError, MapSpec, Point, find_map_spec, load_map_spec
from .result import MapResult, checkpoint_path, open_checkpoint, read_checkpoint
from .run import run_map, solve_chain_serial

__all__ = ["SEED_SPEEDS_RPM", "SEED_DP_BAR", "SEED_DISPLACEMENTS", "Grid", "MapSpec",
           "load_map_spec", "find_map_spec", "Rig", "MapResult", "run_map", "InlineExecutor",
           "solve_chain_serial", "MapError", "Point", "cores", "checkpoint_path",
           "read_checkpoint", "open_checkpoint"]
