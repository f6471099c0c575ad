"""The hindsight bound without enumerating subsets: an implicit hitting set.

The bound (:mod:`seeplan.planning.bound`) is the fewest objects ``S`` whose
true shapes, with the prior's decisions for every other object, (a) decide
every check of some plan of the shortest feasible length, and (b) decide a
failing check of every shorter plan.

(a) is one clingo optimisation (``bound.lp`` with ``hitting.lp``): the
planner at the shortest horizon, every basis set to its truth, a choice of
objects, and a basis *decided* once one of its deciding sets is chosen
(precomputed here through :func:`seeplan.world.checks.decide`, the one
definition).  ``#minimize`` gives the fewest objects that prove some
shortest plan.

(b) is a universal over plans, so it enters as cuts: a candidate ``S`` is
handed to a :class:`~seeplan.planning.knowing.KnowledgePlanner`, which looks
for a shorter plan none of whose checks is decided to fail.  Each one found
is truly infeasible; every certificate must decide one of its failing
bases, and that disjunction is added as a constraint.

The optimisation is the costly part, so the cuts are collected first
against a master over objects alone (a hitting set of the cuts, solved in
milliseconds; each cut one solver call at a shorter horizon).  Its optimum
is also a lower bound for (a).  Then the optimisation runs with every cut
and that bound; should its optimum leave a shorter plan standing, that plan
is cut too and the optimum re-solved.  Each cut is implied by every
certificate, so the last optimum is the least one: the two forms agree.
"""

from __future__ import annotations

import time
from collections.abc import Iterable

import clingo
from clingo import Function

from seeplan.feasibility.priors import Prior
from seeplan.planning.bound import Bound, BoundTimeout, knowledge_of
from seeplan.planning.facts import basis_atom
from seeplan.planning.knowing import KnowledgePlanner
from seeplan.planning.planner import QUIET, Deadline, Planner, plan_problem, read_encoding
from seeplan.planning.status import Status
from seeplan.world.checks import Basis, all_bases, plan_checks
from seeplan.world.task import Instance


def decision_facts(inst: Instance, prior: Prior) -> str:
    """``decided_free/1`` and ``decided_by/2,3`` for every basis: its
    minimal deciding sets (the empty set, one object, or both it needs)."""
    p = inst.problem
    nothing = knowledge_of(inst, prior, ())
    alone = {o: knowledge_of(inst, prior, (o,)) for o in p.objects}
    lines = []
    for b in all_bases(p.objects, model=p.check_model):
        atom = basis_atom(b)
        if nothing.decide(b) is not None:
            lines.append(f"decided_free({atom}).")
            continue
        singles = [o for o in b.needs if alone[o].decide(b) is not None]
        lines += [f"decided_by({atom},{o})." for o in singles]
        if not singles:  # every object it needs, known, decides it: the truth
            lines.append(f"decided_by({atom},{','.join(b.needs)}).")
    return "\n".join(lines) + "\n"


class _Master:
    """The fewest chosen objects under the cuts (``hitting.lp``): over the
    objects alone, or with a plan of the ``prove`` horizon whose checks they
    all decide (``bound.lp``'s step part, the planner's domain)."""

    def __init__(self, inst: Instance, prior: Prior, facts: str, prove: int | None) -> None:
        p = inst.problem
        self.prove, self.cuts, self.planner = prove, 0, None
        self.found: list[list[Basis]] = []  # the failing bases of each cut
        if prove is None:
            self.ctl = clingo.Control(["0", "--opt-mode=opt", *QUIET])
            names = "".join(f"object({o})." for o in p.objects)
            self.ctl.add("base", [], read_encoding("bound.lp") + read_encoding("hitting.lp") + names + facts)
            self.ctl.ground([("base", [])])  # base only: no plan to prove
            return
        self.planner = Planner(p, extra=("bound.lp", "hitting.lp"), facts=facts)
        self.ctl = self.planner.ctl
        truth = knowledge_of(inst, prior, p.objects)
        self.planner.assign_each((basis_atom(b), truth.decide(b) is True) for b in all_bases(p.objects, model=p.check_model))
        # lever 1 holds for a feasible plan of the shortest length (levers.py), and every plan proven is one
        self.planner.assign([Function("prune", [])], True)

    def _add(self, text: str) -> None:
        self.cuts += 1
        name = f"cut_{self.cuts}"
        self.ctl.add(name, [], text)
        self.ctl.ground([(name, [])])

    def cut(self, bases: Iterable[Basis]) -> None:
        """Every certificate decides one of these failing bases."""
        bases = sorted(bases, key=str)
        self.found.append(bases)
        head = f"cut({self.cuts + 1})"
        self._add("".join(f"{head} :- decided({basis_atom(b)}). " for b in bases) + f":- not {head}.")

    def at_least(self, k: int) -> None:
        """Every certificate chooses ``k`` objects or more."""
        if k > 0:
            self._add(f":- #count{{ X : chosen(X) }} < {k}.")

    def least(self, deadline: Deadline) -> tuple[str, ...] | None:
        """The fewest chosen objects; None past the deadline."""
        if self.planner is not None:
            found = self.planner.best_symbols(self.prove, deadline)  # type: ignore[arg-type]
            if found is None:
                if self.planner.interrupted:
                    return None
                raise AssertionError("the true shapes of every object always certify")  # pragma: no cover
            symbols = found[0]
        else:
            symbols = []
            with self.ctl.solve(yield_=True) as handle:
                for model in handle:
                    symbols = model.symbols(shown=True)
        return tuple(sorted(s.arguments[0].name for s in symbols if s.name == "chosen"))


class _Expired(Exception):
    pass


class _Refuter:
    """A shorter plan that the chosen objects leave standing, as a cut."""

    def __init__(self, inst: Instance, prior: Prior, last: int) -> None:
        self.inst, self.prior, self.last = inst, prior, last
        self.kp = KnowledgePlanner(inst.problem, knowledge_of(inst, prior, ()))
        self.truth = knowledge_of(inst, prior, inst.problem.objects)

    def failing(self, chosen: tuple[str, ...], deadline: Deadline) -> set | None:
        """None: every plan up to ``last`` steps has a check the chosen
        objects decide to fail.  Else the failing bases of one that has not."""
        self.kp.sync(knowledge_of(self.inst, self.prior, chosen))
        p = self.inst.problem
        for h in range(self.last, self.kp.planner.first_horizon - 1, -1):
            plan = self.kp.first(h, decided_only=False, deadline=deadline)
            if self.kp.planner.interrupted:
                raise _Expired
            if plan is not None:
                bases = {c.basis for _, c in plan_checks(p.grid, p.init, plan.moves, model=p.check_model) if self.truth.decide(c) is True}
                if not bases:
                    raise AssertionError(f"{p.name}: a plan of {h} steps passes every true check")  # pragma: no cover
                return bases
        return None


def _settle(master: _Master, refuter: _Refuter, deadline: Deadline) -> tuple[tuple[str, ...], int]:
    """The master's optimum once no shorter plan stands against it, and the
    rounds it took."""
    rounds = 0
    while True:
        if deadline.expired:
            raise _Expired
        rounds += 1
        chosen = master.least(deadline)
        if chosen is None:
            raise _Expired
        bases = refuter.failing(chosen, deadline)
        if bases is None:
            return chosen, rounds
        master.cut(bases)


def least_queries_hitting(inst: Instance, prior: Prior, timeout: float | None = None) -> Bound:
    """The hindsight bound of ``inst`` under ``prior``, equal to
    :func:`~seeplan.planning.bound.least_queries` (see the module);
    BoundTimeout past ``timeout`` seconds (checked between solver calls)."""
    start = time.perf_counter()
    deadline = Deadline(timeout)
    p = inst.problem
    found = plan_problem(p, inst.shapes, timeout=timeout)
    if found.status is Status.TIMEOUT:
        raise BoundTimeout(f"{p.name}: no bound within {timeout:g} s (the shortest plan alone took longer)")
    shortest = len(found.plans[0]) if found.plans else None
    facts = decision_facts(inst, prior)
    refuter = _Refuter(inst, prior, shortest - 1 if shortest is not None else p.max_steps)
    cuts = _Master(inst, prior, facts, None)
    rounds = 0
    try:
        refuting, rounds = _settle(cuts, refuter, deadline)
        if shortest is None:  # nothing to prove: the fewest that refute every plan
            chosen = refuting
        else:
            prover = _Master(inst, prior, facts, shortest)
            for bases in cuts.found:
                prover.cut(bases)
            prover.at_least(len(refuting))  # refuting alone takes that many
            chosen, more = _settle(prover, refuter, deadline)
            rounds += more
    except _Expired:
        raise BoundTimeout(f"{p.name}: no bound within {timeout:g} s ({rounds} rounds, "
                           f"{len(cuts.found)} shorter plans cut)") from None
    return Bound(p.name, prior.name, len(chosen), chosen, shortest, time.perf_counter() - start, rounds)
