"""Objects named by where they stand: a renaming of a problem that its
objects' names cannot change.

Two problems that differ only in their objects' names have the same
canonical problem, so whatever is computed from it (a solver's search, a
tie broken by order) is the same for both, up to the renaming back.  The
canonical order of the objects is by the cell under their stack (row, then
column) and, within a stack, from the bottom up; objects are named ``c01``,
``c02``, ... in that order.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from seeplan.world.grid import Cell
from seeplan.world.state import State
from seeplan.world.task import Goal, Move, Plan, Problem


@dataclass(frozen=True)
class Renaming:
    """original -> canonical (``forward``) and back."""

    forward: dict[str, str]

    @property
    def back(self) -> dict[str, str]:
        return {v: k for k, v in self.forward.items()}

    def rank(self, obj: str) -> str:
        """A sort key of an original object that its name does not decide: its canonical name."""
        return self.forward[obj]

    def problem(self, p: Problem) -> Problem:
        """``p`` with every object renamed (cells and orientations stay)."""
        f = self._name
        init = State.of({f(o): f(loc) for o, loc in p.init.at}, {f(o): r for o, r in p.init.ori})
        goal = Goal(below=tuple((f(a), f(b)) for a, b in p.goal.below),
                    at=tuple((f(a), f(b)) for a, b in p.goal.at),
                    orientation=tuple((f(a), r) for a, r in p.goal.orientation))
        return replace(p, init=init, goal=goal)

    def plan(self, plan: Plan, back: bool = False) -> Plan:
        """A plan of the original problem in canonical names (``back``: the other way)."""
        m = self.back if back else self.forward
        return Plan(tuple(Move(m.get(x.obj, x.obj), m.get(x.to, x.to), x.orientation) for x in plan.moves))

    def _name(self, x: str) -> str:
        return self.forward.get(x, x)


def canonical(p: Problem) -> Renaming:
    """The canonical names of ``p``'s objects (see the module)."""
    s = p.init

    def key(o: str) -> tuple[int, int, int]:
        c = p.grid.cell(s.table_cell(o)) or Cell(0, 0)
        return (c.x, c.y, len(s.supports(o)))

    order = sorted(p.objects, key=key)
    return Renaming({o: f"c{k + 1:02d}" for k, o in enumerate(order)})
