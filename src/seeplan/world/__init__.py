"""The tabletop world: grid, orientations, shapes, states, tasks and geometry.

Pure Python: no clingo, no open3d.
"""

from seeplan.world.catalogue import Catalogue, CatalogueError, packaged_catalogue
from seeplan.world.geometry import Thresholds, blocks, reach_blocked, stable, unstackable
from seeplan.world.grid import Cell, Grid
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.state import State, StateError
from seeplan.world.task import Goal, Move, Plan, Problem

__all__ = [
    "Catalogue",
    "CatalogueError",
    "Cell",
    "Goal",
    "Grid",
    "Move",
    "Orientation",
    "Plan",
    "Problem",
    "Shape",
    "State",
    "StateError",
    "Thresholds",
    "blocks",
    "reach_blocked",
    "packaged_catalogue",
    "stable",
    "unstackable",
]
