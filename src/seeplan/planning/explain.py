"""Why no plan exists: a minimal set of goal conjuncts, check outcomes and
the step bound that together leave no plan.

The elements are assumption literals of clingo: ``drop_goal(G)`` false keeps
goal conjunct G (``goal.lp``), a check basis's external true makes it fail
(``checks.lp``; only checks the strategy actually decided to fail count),
and the step bound is the horizons searched (``max_steps``, or
``max_steps + EXTRA_STEPS`` without it).  A set is *unsolvable* when every
horizon up to its bound is unsatisfiable under its assumptions; clingo's
unsatisfiable cores of those calls, united, give a smaller unsolvable set.
Shrinking is deletion-based: the bound, then each goal conjunct, with every
check present; then the checks, with core refinement (drop a run of them; if
the rest is still unsolvable, keep only the checks its cores name; else halve
the run).  The result is
minimal: dropping any one element listed makes the instance solvable.
(clingexplaid shrinks the core of one solve call; ours spans several
horizons, so the loop is written here.)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from clingo import Function, Symbol

from seeplan.planning.facts import basis_atom, const
from seeplan.planning.planner import Planner
from seeplan.wording import counted
from seeplan.world.checks import Basis, Candidates, all_bases
from seeplan.world.reasons import why_entry
from seeplan.world.shapes import Orientation
from seeplan.world.task import Problem

EXTRA_STEPS = 4  # how far past max_steps the bound is relaxed
BOUND = "max_steps"


@dataclass
class Explanation:
    goals: list[dict]
    checks: list[dict]
    max_steps: int | None  # a larger bound that allows a plan, when the bound is part of the reason
    bound_needed: bool
    unseen: list[str]
    text: str
    bases: list[Basis] = field(default_factory=list)  # the listed checks, as world bases

    def to_json(self) -> dict:
        out: dict[str, Any] = {"goals": self.goals, "checks": self.checks, "text": self.text}
        if self.max_steps is not None:
            out["max_steps"] = self.max_steps
        if self.unseen:
            out["never_looked_at"] = self.unseen
        return out


def goal_items(p: Problem) -> list[tuple[dict, Symbol]]:
    """Each goal conjunct in the file format, with its ``drop_goal`` external."""
    out = [({"below": [loc, o]}, Function("below", [const(loc), const(o)])) for loc, o in p.goal.below]
    out += [({"at": [o, loc]}, Function("at", [const(o), const(loc)])) for o, loc in p.goal.at]
    out += [({"orientation": [o, r.value]}, Function("ori", [const(o), const(Orientation(r).value)]))
            for o, r in p.goal.orientation]
    seen, items = set(), []
    for item, g in out:  # a conjunct stated twice is one conjunct
        if g not in seen:
            seen.add(g)
            items.append((item, Function("drop_goal", [g])))
    return items


class _Search:
    def __init__(self, p: Problem, goals: list[Symbol], checks: dict[Symbol, Basis]) -> None:
        self.p, self.goals, self.checks = p, goals, checks
        self.planner = Planner(p, levers=False)  # goals are dropped by assumption: lever 4 reads the whole goal
        self.last_sat = p.max_steps  # the horizon that last had a plan: tried first

    def assumptions(self, s: set) -> list[tuple[Symbol, bool]]:
        out = [(g, g not in s) for g in self.goals]  # drop_goal true: the goal is left out
        out += [(c, c in s) for c in self.checks]  # true: the check fails
        return out

    def core(self, s: set) -> set | None:
        """None when ``s`` leaves a plan, else the elements of ``s`` its cores name."""
        top = self.p.max_steps if BOUND in s else self.p.max_steps + EXTRA_STEPS
        named: set = {BOUND} if BOUND in s else set()
        order = sorted(range(top + 1), key=lambda h: h != self.last_sat)
        for h in order:
            c = self.planner.core(h, self.assumptions(s))
            if c is None:
                self.last_sat = h
                return None
            named |= {sym for sym, value in c if (sym in self.goals and not value) or (sym in self.checks and value)}
        return named & s

    def minimal(self) -> set:
        # The bound first, then each goal, with every check still there: prefer
        # reasons that hold for any bound and name few goals.  Then the checks,
        # refined by the cores of what is left.
        s = {BOUND, *self.goals, *self.checks}
        assert self.core(s) is not None, "explain() needs an instance without a plan"
        for e in [BOUND, *self.goals]:
            if self.core(s - {e}) is not None:
                s = s - {e}
        core = self.core(s)
        assert core is not None  # s kept no plan possible at every step above
        s = core | (s - set(self.checks))
        # dropped a run at a time, halved when the rest leaves a plan: most candidate checks play no
        # part, and one that is needed stays needed as others go (fewer failing checks leave more plans)
        runs = [[e for e in self.checks if e in s]]
        while runs:
            run = [e for e in runs.pop() if e in s]
            if not run:
                continue
            rest = self.core(s - set(run))
            if rest is not None:
                s = rest | (s - set(run) - set(self.checks))
            elif len(run) > 1:
                runs += [run[len(run) // 2:], run[:len(run) // 2]]
        return s

    def shortest_beyond(self) -> int | None:
        """The smallest larger bound under which the whole instance has a plan."""
        every = self.assumptions({*self.goals, *self.checks})
        for h in range(self.p.max_steps + 1, self.p.max_steps + EXTRA_STEPS + 1):
            if self.planner.core(h, every) is None:
                return h
        return None


def explain(p: Problem, decide: Callable[[Basis], bool | None], candidates: Candidates,
            unseen: Sequence[str] = ()) -> Explanation:
    """A minimal reason why ``p`` has no plan, from the checks ``decide``
    says fail (their reasons from ``candidates``)."""
    items = goal_items(p)
    checks = {basis_atom(b): b for b in all_bases(p.objects, model=p.check_model) if decide(b) is True}
    search = _Search(p, [g for _, g in items], checks)
    s = search.minimal()
    goals = [item for item, g in items if g in s]
    failing = [why_entry(None, checks[c], candidates, p.thresholds) for c in checks if c in s]
    bound = BOUND in s
    beyond = search.shortest_beyond() if bound else None
    return Explanation(goals, failing, beyond, bound, sorted(unseen),
                       _text(p, goals, failing, bound, beyond, sorted(unseen)), [checks[c] for c in checks if c in s])


def _goal_text(g: dict) -> str:
    (kind, (a, b)), = g.items()
    return {"below": f"{a} under {b}", "at": f"{a} at {b}", "orientation": f"{a} {b}"}[kind]


def _text(p: Problem, goals: list[dict], failing: list[dict], bound: bool, beyond: int | None,
          unseen: list[str]) -> str:
    want = " and ".join(_goal_text(g) for g in goals) or "the goal"
    parts = [f"No plan reaches {want}" + (f" within {counted(p.max_steps, 'step')}" if bound else "")]
    groups: dict[tuple, list[str]] = {}
    for c in failing:  # one line per pair of objects, however many orientations
        groups.setdefault((c["check"], tuple(c["objects"])), []).append(c["reason"])
    reasons = [rs[0] + (f" (and in {len(rs) - 1} other orientations)" if len(rs) > 1 else "")
               for rs in groups.values()]
    if reasons:
        shown = "; ".join(reasons[:4]) + (f"; and {len(reasons) - 4} more" if len(reasons) > 4 else "")
        parts.append(f"because {shown}")
    text = ", ".join(parts) + "."
    if bound:
        text += (f" A plan needs {beyond} steps (max_steps: {beyond} allows one)." if beyond is not None
                 else f" Not within {p.max_steps + EXTRA_STEPS} steps either.")
    if unseen:
        text += f" Never looked at: {', '.join(unseen)}."
    return text
