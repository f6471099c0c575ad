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
from seeplan.world.reach import LEVELS, level_of, leveled, near_cell, next_level
from seeplan.world.shapes import Orientation
from seeplan.world.task import Problem

Part = tuple[str, Orientation]


def _level(k: int) -> str:
    return f"l{k}"


class ReachExport:
    """The blockers of every part and orientation, by side, from ``fails`` (basis -> bool)."""

    def __init__(self, p: Problem, objects: list[str], fails: Callable, nocell: str) -> None:
        self.p, self.objects, self.nocell = p, objects, nocell
        self.names: dict[str, Part] = {}  # a variant's action name -> its part
        self.sides = p.check_model.reach or ()
        self.levels = p.check_model.levels
        self.blockers: dict[Part, dict[str, list[Part]]] = {(o, r): {} for o in objects for r in Orientation}
        for b in all_bases(objects, model=CheckModel(False, self.sides)):
            if isinstance(b, Blocks) and b.part is not None and b.r_part is not None and fails(b):
                self.blockers[(b.part, b.r_part)].setdefault(b.side, []).append((b.blocker, b.r_blocker))
        for (o, r), by in self.blockers.items():  # raised, by the orientations alone (no basis: reach.always)
            for rb, ro, side in sorted(p.check_model.always):
                if ro == r.value and side in self.sides:
                    by.setdefault(side, []).extend((b, Orientation(rb)) for b in objects if b != o)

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
        cells: dict[str, str] = {}  # one cell parameter per side, whatever the level: the same cell
        for side in (s for s in self.sides if self.blockers[part].get(s)):
            base = leveled(side)[0]
            if base not in cells:
                cells[base] = n = f"?n{len(cells)}"
                kept.append(f"{n} - cell")
                more.append(f"(near {base} {n} {cell})")
            at = _level(leveled(side)[1]) if self.levels else None
            more += [f"(not {self.lies(b, rb.value, cells[base], at)})" for b, rb in sorted(self.blockers[part][side])]
        full = f"{name}-{obj}-{orient.value}"
        self.names[full] = part
        return full, " ".join(kept), bind(pre) + more, bind(dele), bind(add), cost

    def predicates(self) -> list[str]:
        if not self.levels:
            return ["(near ?s - side ?cb - cell ?c - cell)", "(lies ?b - obj ?rb - orient ?c - cell)"]
        return ["(near ?s - side ?cb - cell ?c - cell)", "(lies ?b - obj ?rb - orient ?c - cell ?l - level)",
                "(next-level ?l - level ?r - orient ?l2 - level)"]

    def constants(self) -> list[str]:
        return [f"  {' '.join(dict.fromkeys(leveled(side)[0] for side in self.sides))} - side",
                *([f"  {' '.join(_level(k) for k in range(len(LEVELS)))} - level"] if self.levels else [])]

    def types(self) -> str:
        return " side level" if self.levels else " side"

    def lies(self, o: str, r: str, c: str, level: str | None = None) -> str:
        """``o`` lies ``r`` with its stack on ``c`` (at ``level``, when levels are measured)."""
        return f"(lies {o} {r} {c} {level})" if self.levels and level else f"(lies {o} {r} {c})"

    def picked(self) -> tuple[list[str], list[str]]:
        """A pick's parameters and the atom its object lies by (held, it lies nowhere)."""
        return (["?lold - level"] if self.levels else []), [self.lies("?o", "?rold", "?co", "?lold")]

    def placed(self, to_cell: bool, dest: str) -> tuple[list[str], list[str], list[str]]:
        """A place's parameters, preconditions and the atom it adds: the object lies at ``dest``, at
        level 0 on a cell, one up from the object it goes onto by that object's orientation."""
        if not self.levels:
            return [], [], [self.lies("?o", "?r", dest)]
        if to_cell:
            return [], [], [self.lies("?o", "?r", dest, _level(0))]
        return (["?rto - orient", "?lto - level", "?l - level"],
                [self.lies("?to", "?rto", dest, "?lto"), "(next-level ?lto ?rto ?l)"],
                [self.lies("?o", "?r", dest, "?l")])

    def init_facts(self) -> list[str]:
        """Each cell's neighbour on every side (``nocell``: none), where each part lies, and with
        levels how they rise."""
        grid, s = self.p.grid, self.p.init
        bases = dict.fromkeys(leveled(side)[0] for side in self.sides)
        out = [f"(near {side} {near_cell(grid, c.name, side) or self.nocell} {c.name})"
               for side in bases for c in grid.cells]
        out += [self.lies(o, s.ori_is[o].value, s.table_cell(o), _level(level_of(s.is_at, s.ori_is, o)))
                for o in self.objects]
        if self.levels:
            out += [f"(next-level {_level(k)} {r.value} {_level(next_level(k, r))})"
                    for k in range(len(LEVELS)) for r in Orientation]
        return out
