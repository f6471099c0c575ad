"""PDDL export of the domain the ASP encodes, for the planning peers.

One domain file per instance (the instance's cells, objects and
orientations are domain constants, so goal-specific fluents can name them)
and one problem file.  Requirements: ``:strips :typing
:negative-preconditions :equality``, all supported by Fast Downward and
SymK, and ``:action-costs`` in the optimal form; no conditional effects,
no quantifiers, no derived predicates, so A* with LM-cut applies.

A move is three actions, ``pick``, ``place`` and ``release`` (it forgets
where the object came from; the optimal form folds it into ``place``):
every plan runs them in this order, so a PDDL plan's length is 3 (or 2)
times its number of moves, and the other parameters follow from the state,
so PDDL plans and seeplan plans correspond one to one and shortest is
shortest.  The optimal form (for A*) adds ``:action-costs``: ``pick``
costs 0 and ``place`` 1, so a plan's cost is its number of moves; the
top-k form has unit costs (zero-cost actions made SymK's plan
reconstruction ten times slower), so cost is three times the moves.  The split keeps grounding small (each part takes
only the parameters it needs; one action per move would ground the product
of source and destination), and no action deletes an atom its
precondition does not hold (the planners' translators turn such blind
deletes into conditional effects, which SymK's transition relations
choke on).

The model, rule by rule (the ASP's C+ laws):

* ``(at ?o ?l)``, ``(ori ?o ?r)``: the fluents is_at and ori_is; ``pick``
  deletes them, ``place`` adds the new ones.
* ``(clear ?l)``: nothing stands at ``?l``; ``pick`` needs the object
  clear (nothing on it), ``place`` a clear destination that is not where
  the object came from (``picked-from``: a move must change the location)
  nor the object itself.  The destination cannot be above the object: it
  carries nothing.
* ``(tcell ?o ?c)``: the grid cell under ``?o``'s stack, kept when a goal
  names a cell under an object or when checks are compiled.
* ``(above ?o P)``: P is under ``?o`` (is_below(P, o)), kept for each
  object P a goal names as a lower; ``pick`` clears it, ``place`` onto
  ``?t`` sets it from ``?t`` (``?t`` is P, is above P, or neither:
  exclusive action variants).
* ``--checks all``: the checks, decided from the true shapes, become static
  facts: ``(unstackable ?o ?r ?p ?rp)`` for the stack check of the object
  placed upon, and ``(blocks ?o ?r)``.  ``(tall-at ?b ?c)`` (``?b`` blocks
  as it lies, its stack on ``?c``) is set by two variants of ``place`` (it
  blocks as placed, or not) and cleared by ``pick``, so a held object
  blocks nothing (the ASP's "every other object").  Every cell has one
  ``(front ?f ?c)``, ``nocell`` (never clear, never holding anything) when
  none is in front; ``pick`` needs no blocker in front of the object's
  cell, ``place`` none in front of the destination's.
* Under a measured reach relation the reach checks are
  :mod:`seeplan.planning.pddl_reach`'s instead of ``front``, ``tall-at`` and
  ``blocks``: a variant of pick and place per part and orientation, whose
  blockers may not ``lies`` on the cells ``near`` the reached one.
* Whole towers (``--checks all`` under a relation that measured what each
  stack carries): ``(room ?o ?h)``, how many more objects the column topped
  by ``?o`` takes, set by ``place`` (:mod:`seeplan.planning.rooms`).
* One move per step: PDDL's sequential plans.  *The goal first reached at
  the last step* has no PDDL form as such; a shortest plan satisfies it
  anyway (else a prefix would be shorter), so the optimal export
  (``first_reach=False``) leaves it out.  The exact export (for top-k)
  adds to ``pick`` the precondition "the goal does not hold yet", as k
  exclusive variants (goal literals 1..i-1 hold and literal i does not), so
  longer plans that pass through the goal are not plans here either.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from itertools import product

from seeplan.planning import rooms
from seeplan.planning.pddl_reach import Part, ReachExport
from seeplan.world.checks import Blocks, StackCheck, all_bases
from seeplan.world.geometry import CheckModel
from seeplan.world.shapes import Orientation
from seeplan.world.task import Move, Plan, Problem

NOCELL = "nocell"


def pddl_name(name: str) -> str:
    """An instance name as a PDDL identifier (a letter, then letters, digits,
    ``-`` and ``_``); the instance's own name stays in the header comment."""
    ident = "".join(ch if ch.isascii() and (ch.isalnum() or ch in "-_") else "-" for ch in name.lower())
    return ident if ident[:1].isalpha() else f"i-{ident}"


def _comment(text: str) -> str:
    return " ".join(text.split())  # one line whatever the name holds
Action = tuple[str, str, list[str], list[str], list[str], int]  # name, parameters, pre, del, add, cost
REQUIREMENTS = "(:requirements :strips :typing :negative-preconditions :equality)"


@dataclass(frozen=True)
class Export:
    domain: str
    problem: str
    first_reach: bool
    checks: bool
    parts: dict[str, tuple[str, str]] = field(default_factory=dict)  # a variant's action -> (object, orientation)


def _lit(pred: str, *args: str, neg: bool = False) -> str:
    atom = f"({pred} {' '.join(args)})"
    return f"(not {atom})" if neg else atom


def _goal_literals(p: Problem) -> list[tuple[str, ...]]:
    """The goal as PDDL atoms (predicate, args)."""
    cells = {c.name for c in p.grid.cells}
    out: list[tuple[str, ...]] = []
    for lower, obj in p.goal.below:
        out.append(("tcell", obj, lower) if lower in cells else ("above", obj, lower))
    out += [("at", o, loc) for o, loc in p.goal.at]
    out += [("ori", o, r.value) for o, r in p.goal.orientation]
    return out


@dataclass
class _Model:
    p: Problem
    checks: Callable | None  # basis -> bool (fails), from the true shapes; None: no checks
    first_reach: bool

    def __post_init__(self) -> None:
        self.cells = [c.name for c in self.p.grid.cells]
        self.objects = list(self.p.objects)
        self.anchors = sorted({lo for lo, _ in self.p.goal.below if lo not in self.cells})
        self.goal = _goal_literals(self.p)
        self.tcell = self.checks is not None or any(g[0] == "tcell" for g in self.goal)
        self.towers = self.checks is not None and self.p.stability.has_loads
        self.rooms = list(rooms.LEVELS) if self.towers else []
        self.reach = (ReachExport(self.p, self.objects, self.checks, NOCELL)  # a measured reach: pddl_reach's
                      if self.checks is not None and self.p.check_model.reach is not None else None)
        self.front = self.checks is not None and self.reach is None  # the rule's cell in front, tall-at

    # -- actions -----------------------------------------------------------
    def actions(self) -> Iterator[tuple[str, str, list[str], list[str], list[str], int]]:
        """(name, params, preconditions, deletes, adds, cost) of every action variant."""
        talls = (True, False) if self.front else (None,)
        parts: list = self.reach.parts() if self.reach is not None else [None]
        if self.first_reach:
            for (k, not_yet), tall, held, part in product(enumerate(self._not_yet()), talls, self._held_cases(),
                                                          parts):
                yield self._reaching(self._guarded_pick(not_yet, k, tall, held), part, "?rold", "?co")
        else:
            for part in parts:
                yield self._reaching(self._pick(), part, "?rold", "?co")
        for to_cell, tall, part in product((True, False), talls, parts):
            for cases in (self._anchor_cases() if not to_cell else [()]):
                yield self._reaching(self._place(to_cell, tall, cases), part, "?r", "?to" if to_cell else "?cd")
        if self.first_reach:
            yield ("release", "?from - loc", ["(placed)", "(picked-from ?from)"], ["(placed)", "(picked-from ?from)"],
                   ["(handempty)"], 0)

    def _reaching(self, action: Action, part: Part | None, r: str, cell: str) -> Action:
        """``action`` as the variant for ``part`` under a measured reach (:mod:`pddl_reach`)."""
        if part is None or self.reach is None:
            return action
        return self.reach.variant(action, part, r, cell)

    def _held_cases(self) -> list[tuple[tuple[str, bool], ...]]:
        """For a pick: per goal anchor P, whether P is under the object (so the
        pick deletes ``(above ?o P)`` under a precondition, never blindly)."""
        return list(product(*[[(a, True), (a, False)] for a in self.anchors]))

    def _anchor_cases(self) -> list[tuple[tuple[str, str], ...]]:
        """For a place onto object ?to: per goal anchor P, ?to is P, is above P,
        or neither (at most one anchor equal)."""
        every = product(*[[(a, "eq"), (a, "above"), (a, "no")] for a in self.anchors])
        return [c for c in every if sum(kind == "eq" for _, kind in c) <= 1]

    def _not_yet(self) -> list[list[str]]:
        """Preconditions "the goal does not hold yet", as exclusive variants."""
        if not self.first_reach:
            return [[]]
        lits = [_lit(*g) for g in self.goal]
        return [lits[:i] + [_lit(*self.goal[i], neg=True)] for i in range(len(lits))] or [[]]

    def _pick(self) -> Action:
        """The optimal export's pick: ``place`` deletes the old values blindly
        (cheap for A*; fewer action variants)."""
        params = ["?o - obj", "?from - loc"]
        pre = ["(handempty)", "(at ?o ?from)", "(clear ?o)"]
        dele = ["(handempty)", "(at ?o ?from)"]
        add = ["(holding ?o)", "(picked-from ?from)", "(clear ?from)"]
        if self.reach is not None:
            more, lies = self.reach.picked()
            params += ["?co - cell", "?rold - orient", *more]
            pre += ["(tcell ?o ?co)", "(ori ?o ?rold)", *lies]
            dele += lies  # a held object lies nowhere
        elif self.checks is not None:
            params += ["?co - cell", "?cf - cell"]
            pre += ["(tcell ?o ?co)", "(front ?cf ?co)"]
            pre += [f"(not (tall-at {b} ?cf))" for b in self.objects]  # the object itself is not in front
            dele += [f"(tall-at ?o {c})" for c in self.cells]  # a held object blocks nothing
        return "pick", " ".join(params), pre, dele, add, 0

    def _guarded_pick(self, not_yet: list[str], k: int, tall: bool | None,
                      held: Sequence[tuple[str, bool]]) -> Action:
        """The top-k export's pick: every delete is of an atom the precondition
        holds true (a blind delete becomes a conditional effect in the
        planners' translation, which symbolic search pays dearly for)."""
        name = "pick" + (f"-g{k}" if self.first_reach else "")
        if tall is not None:
            name += "-tall" if tall else "-low"
        name += "".join(f"-{'on' if on else 'off'}-{a}" for a, on in held)
        params = ["?o - obj", "?from - loc", "?rold - orient"]
        pre = ["(handempty)", "(at ?o ?from)", "(clear ?o)", "(ori ?o ?rold)", *not_yet]
        dele = ["(handempty)", "(at ?o ?from)", "(ori ?o ?rold)"]
        add = ["(holding ?o)", "(picked-from ?from)", "(clear ?from)"]
        if self.tcell:
            params.append("?co - cell")
            pre.append("(tcell ?o ?co)")
            dele.append("(tcell ?o ?co)")
        if self.towers:
            params.append("?hold - rlevel")
            pre.append("(room ?o ?hold)")
            dele.append("(room ?o ?hold)")
        for a, on in held:
            pre.append(_lit("above", "?o", a, neg=not on))
            if on:
                dele.append(f"(above ?o {a})")
        if self.reach is not None:
            more, lies = self.reach.picked()
            params += more
            pre += lies
            dele += lies  # a held object lies nowhere
        elif self.checks is not None:
            params.append("?cf - cell")
            pre.append("(front ?cf ?co)")
            pre += [f"(not (tall-at {b} ?cf))" for b in self.objects]  # the object itself is not in front
            pre.append(_lit("tall-at", "?o", "?co", neg=not tall))
            if tall:
                dele.append("(tall-at ?o ?co)")  # a held object blocks nothing
        return name, " ".join(params), pre, dele, add, 0

    def _place(self, to_cell: bool, tall: bool | None, cases: Sequence[tuple[str, str]]) -> Action:
        name = "place-" + ("cell" if to_cell else "obj")
        if tall is not None:
            name += "-tall" if tall else "-low"
        for a, kind in cases:
            name += f"-{kind}-{a}"
        params = ["?o - obj", f"?to - {'cell' if to_cell else 'obj'}", "?r - orient"]
        pre = ["(holding ?o)", "(clear ?to)", "(not (picked-from ?to))"]
        dele = ["(holding ?o)", "(clear ?to)"]
        add = ["(at ?o ?to)", "(ori ?o ?r)"]
        if self.first_reach:  # the guarded pick deleted the old values; release forgets the source
            add.append("(placed)")
        else:  # blind deletes of the old values, cheap for A*
            dele += [f"(ori ?o {r.value})" for r in Orientation]
            dele += [f"(tcell ?o {c})" for c in self.cells] if self.tcell else []
            dele += [f"(above ?o {a})" for a in self.anchors]
            dele += [f"(picked-from {loc})" for loc in (*self.cells, *self.objects)]
            dele += [f"(room ?o {h})" for h in self.rooms]
            add.append("(handempty)")
        if not to_cell:
            pre.append("(not (= ?o ?to))")
        dest = "?to" if to_cell else "?cd"
        if self.tcell:
            if not to_cell:
                params.append("?cd - cell")
                pre.append("(tcell ?to ?cd)")
            add.append(f"(tcell ?o {dest})")
        add += [f"(above ?o {a})" for a, kind in cases if kind in ("eq", "above")]
        for a, kind in cases:
            pre.append({"eq": f"(= ?to {a})", "above": f"(above ?to {a})",
                        "no": f"(not (= ?to {a})) (not (above ?to {a}))"}[kind])
        if self.reach is not None:
            extra, needs, lies = self.reach.placed(to_cell, dest)
            params += extra
            pre += needs
            add += lies
        elif self.checks is not None:
            params.append("?cg - cell")
            pre.append(f"(front ?cg {dest})")
            pre += [f"(not (tall-at {b} ?cg))" for b in self.objects]  # the held object is at no cell
            pre.append("(blocks ?o ?r)" if tall else "(not (blocks ?o ?r))")
            if tall:
                add.append(f"(tall-at ?o {dest})")
        if self.checks is not None:
            if not to_cell:
                params.append("?rt - orient")
                pre += ["(ori ?to ?rt)", "(not (unstackable ?o ?r ?to ?rt))"]
        if self.towers:
            more = rooms.place_part(to_cell)
            params, pre, add = params + more[0], pre + more[1], add + more[2]
        return name, " ".join(params), pre, dele, add, 1

    # -- files ---------------------------------------------------------------
    def domain(self) -> str:
        preds = ["(at ?o - obj ?l - loc)", "(clear ?l - loc)", "(ori ?o - obj ?r - orient)", "(handempty)",
                 "(holding ?o - obj)", "(picked-from ?l - loc)", "(placed)"]
        if self.tcell:
            preds.append("(tcell ?o - obj ?c - cell)")
        if self.anchors:
            preds.append("(above ?o - obj ?p - obj)")
        if self.front:
            preds += ["(front ?f - cell ?c - cell)", "(tall-at ?o - obj ?c - cell)", "(blocks ?o - obj ?r - orient)"]
        if self.reach is not None:
            preds += self.reach.predicates()
        if self.checks is not None:
            preds.append("(unstackable ?o - obj ?r - orient ?p - obj ?rp - orient)")
        if self.towers:
            preds += rooms.PREDICATES
        consts = [f"  {' '.join(self.cells)}{' ' + NOCELL if self.checks is not None else ''} - cell",
                  f"  {' '.join(self.objects)} - obj", f"  {' '.join(r.value for r in Orientation)} - orient",
                  *([f"  {' '.join(self.rooms)} - rlevel"] if self.towers else []),
                  *(self.reach.constants() if self.reach is not None else [])]
        costs = not self.first_reach  # the optimal form: pick costs 0, place 1
        req = REQUIREMENTS[:-1] + (" :action-costs)" if costs else ")")
        lines = [f";; seeplan domain for {_comment(self.p.name)}: {self._header()}",
                 f"(define (domain seeplan-{pddl_name(self.p.name)})", f"  {req}",
                 f"  (:types cell obj - loc orient{' rlevel' if self.towers else ''}{self.reach.types() if self.reach is not None else ''})",
                 "  (:constants", *consts,
                 "  )",
                 "  (:predicates " + " ".join(preds) + ")"]
        if costs:
            lines.append("  (:functions (total-cost) - number)")
        for name, params, pre, dele, add, cost in self.actions():
            lines += [f"  (:action {name}", f"    :parameters ({params})",
                      f"    :precondition (and {' '.join(pre)})",
                      f"    :effect (and {' '.join(f'(not {d})' for d in dele)} {' '.join(add)}"
                      + (f" (increase (total-cost) {cost})" if costs else "") + "))"]
        lines.append(")")
        return "\n".join(lines) + "\n"

    def _header(self) -> str:
        return ("STRIPS with typing, negative preconditions and equality"
                + ("" if self.first_reach else ", action costs") + " (Fast Downward and SymK); "
                f"checks {'compiled from the true shapes' if self.checks is not None else 'none'}; "
                f"goal first reached at the last step {'enforced' if self.first_reach else 'implied by optimality'}; "
                "see seeplan.planning.pddl")

    def problem(self) -> str:
        s = self.p.init
        init = ["(handempty)"] + ([] if self.first_reach else ["(= (total-cost) 0)"])
        for o in self.objects:
            init += [_lit("at", o, s.is_at[o]), _lit("ori", o, s.ori_is[o].value)]
        taken = set(s.is_at.values())
        init += [_lit("clear", loc) for loc in (*self.cells, *self.objects) if loc not in taken]
        if self.tcell:
            init += [_lit("tcell", o, s.table_cell(o)) for o in self.objects]
        init += [_lit("above", o, a) for o in self.objects for a in self.anchors if s.is_below(a, o)]
        if self.checks is not None:
            grid = self.p.grid
            for c in grid.cells if self.front else ():
                f = grid.front_of(c)
                init.append(_lit("front", f.name if f is not None else NOCELL, c.name))
            init += self.reach.init_facts() if self.reach is not None else []
            for b in all_bases(self.objects, model=CheckModel()):  # carry checks: the rooms (planning.rooms)
                if self.checks(b) and isinstance(b, Blocks) and self.front:
                    init.append(_lit("blocks", b.blocker, b.r_blocker.value))
                elif self.checks(b) and isinstance(b, StackCheck):
                    init.append(_lit("unstackable", b.upper, b.r_upper.value, b.lower, b.r_lower.value))
            init += [_lit("tall-at", o, s.table_cell(o)) for o in self.objects
                     if self.front and self.checks(Blocks(o, s.ori_is[o]))]
            init += rooms.init_facts(self.objects, s, self.checks) if self.towers else []
        goal = " ".join(["(handempty)", *(_lit(*g) for g in self.goal)])
        name = pddl_name(self.p.name)
        return "\n".join([f";; seeplan problem {_comment(self.p.name)} (domain seeplan-{name})",
                          f"(define (problem {name})", f"  (:domain seeplan-{name})",
                          "  (:init", *[f"    {a}" for a in init], "  )",
                          f"  (:goal (and {goal}))",
                          *([] if self.first_reach else ["  (:metric minimize (total-cost))"]), ")"]) + "\n"


class Unsayable(ValueError):
    """A problem PDDL cannot say (one line)."""


class NameClash(Unsayable):
    """An object named like one of the domain's types, predicates or actions (one line)."""


def _domain_names(domain: str) -> set[str]:
    """The names the domain defines: its types, predicates, functions and actions."""
    import re

    names = set(re.findall(r"\(:action ([a-z][a-z0-9_-]*)", domain))
    names |= set(re.findall(r"\((?!:)([a-z][a-z0-9_-]*)[ )]", domain.split("(:action")[0]))
    return names | {"cell", "obj", "loc", "orient", "object", "number", "either", "total-cost", "rlevel",
                    "side", *rooms.LEVELS}


def export(p: Problem, fails: Callable | None = None, *, first_reach: bool = True) -> Export:
    """The PDDL of ``p``: no checks (``fails`` None), or checks compiled from
    ``fails(basis) -> bool`` (PRE's view: every basis decided by the true shapes).  NameClash
    when an object is named like one of the domain's own names (PDDL has one namespace);
    Under a measured reach relation the reach checks are :mod:`seeplan.planning.pddl_reach`'s
    (a variant of pick and place per part and orientation)."""
    m = _Model(p, fails, first_reach)
    domain = m.domain()
    clash = sorted(set(p.objects) & _domain_names(domain))
    if clash:
        raise NameClash(f"object name{'s' * (len(clash) > 1)} {', '.join(clash)}: also a name of the PDDL "
                        "domain (a type, predicate or action); rename, or plan with --planner clingo")
    parts = {n.lower(): (o, r.value) for n, (o, r) in m.reach.names.items()} if m.reach is not None else {}
    return Export(domain, m.problem(), first_reach, fails is not None, parts)


def plan_from_actions(actions: list[tuple[str, list[str]]], parts: dict[str, tuple[str, str]] | None = None) -> Plan:
    """A seeplan plan from the PDDL plan's actions (name, [args]): each
    ``place(o, to, r, ...)`` is ``move(o, to, r)``, a measured reach's ``place-…-O-R(to, ...)``
    (``parts``: :attr:`Export.parts`) ``move(O, to, R)``; the picks carry nothing more."""
    moves = []
    for name, args in actions:
        if name.lower().startswith("place"):
            part = (parts or {}).get(name.lower())
            moves.append(Move(part[0], args[0], Orientation(part[1])) if part else
                         Move(args[0], args[1], Orientation(args[2])))
    return Plan(tuple(moves))
