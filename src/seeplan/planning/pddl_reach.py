"""A measured reach relation in PDDL (issue #37): what :mod:`seeplan.planning.pddl`
adds when a reach check names the part in the hand.  STRIPS with negative
preconditions and equality still, so Fast Downward and SymK both take it.

* ``(near ?s ?cb ?c)``, static: ``?cb`` is the cell on side ``?s`` of the hand's
  approach to ``?c`` (:func:`seeplan.world.reach.near_cell`), ``nocell`` when
  none; one fact per cell and side that matters.
* ``(lies ?b ?rb ?c)``: ``?b`` lies ``?rb`` with its stack on cell ``?c``, and is
  not in the hand (``pick`` deletes it, ``place`` adds it anew).
* ``pick`` and ``place`` come in one variant per part and orientation (the part
  as it lies when picked, as the move lays it when placed), named
  ``place-cell-P-R`` and so on, with the part and orientation as constants
  (:attr:`ReachExport.names` maps a variant back to them).  The variant's blockers are the bases ``blocks(B,Rb,P,R,S)``
  that fail, decided from the true shapes (PRE's view) by the one check model:
  for each side S with one, a cell parameter ``?nK`` with ``(near S ?nK C)`` for
  the reached cell C, and ``(not (lies B Rb ?nK))``.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from seeplan.world.checks import Blocks, all_bases
from seeplan.world.geometry import CheckModel
from seeplan.world.reach import near_cell
from seeplan.world.shapes import Orientation
from seeplan.world.task import Problem

PREDICATES = ["(near ?s - side ?cb - cell ?c - cell)", "(lies ?b - obj ?rb - orient ?c - cell)"]
Part = tuple[str, Orientation]


class ReachExport:
    """The blockers of every part and orientation, by side, from ``fails`` (basis -> bool)."""

    def __init__(self, p: Problem, objects: list[str], fails: Callable, nocell: str) -> None:
        self.p, self.objects, self.nocell = p, objects, nocell
        self.names: dict[str, Part] = {}  # a variant's action name -> its part
        self.sides = p.check_model.reach or ()
        self.blockers: dict[Part, dict[str, list[Part]]] = {(o, r): {} for o in objects for r in Orientation}
        for b in all_bases(objects, model=CheckModel(False, self.sides)):
            if isinstance(b, Blocks) and b.part is not None and b.r_part is not None and fails(b):
                self.blockers[(b.part, b.r_part)].setdefault(b.side, []).append((b.blocker, b.r_blocker))

    def parts(self) -> list[Part]:
        return list(self.blockers)

    def variant(self, action: tuple, part: Part, r: str, cell: str) -> tuple:
        """``action`` (name, parameters, pre, del, add, cost) as the variant for ``part``: its object
        ``?o`` and orientation parameter ``r`` become the part's constants, and the part's blockers
        by side are excluded from the cells near ``cell`` (a parameter).  ``self.names`` maps the
        variant's name back to the part."""
        name, params, pre, dele, add, cost = action
        obj, orient = part
        fixed = {"?o": obj, r: orient.value}

        def bind(lits: list[str]) -> list[str]:
            return [re.sub(r"\?[a-z]+(?![\w-])", lambda m: fixed.get(m.group(0), m.group(0)), x) for x in lits]

        kept = [x for x in re.split(r" (?=\?)", params) if x.split(" ")[0] not in fixed]
        more = []
        for k, side in enumerate(s for s in self.sides if self.blockers[part].get(s)):
            kept.append(f"?n{k} - cell")
            more.append(f"(near {side} ?n{k} {cell})")
            more += [f"(not (lies {b} {rb.value} ?n{k}))" for b, rb in sorted(self.blockers[part][side])]
        full = f"{name}-{obj}-{orient.value}"
        self.names[full] = part
        return full, " ".join(kept), bind(pre) + more, bind(dele), bind(add), cost

    def init_facts(self) -> list[str]:
        """Each cell's neighbour on every side (``nocell``: none), and where each part lies."""
        grid, s = self.p.grid, self.p.init
        out = [f"(near {side} {near_cell(grid, c.name, side) or self.nocell} {c.name})"
               for side in self.sides for c in grid.cells]
        return out + [f"(lies {o} {s.ori_is[o].value} {s.table_cell(o)})" for o in self.objects]
