"""INT (ours): decide what is already known, ask only what a plan still needs.

Every check basis (:mod:`seeplan.world.checks`) is three-valued under the
knowledge so far (the oracle's answers and the prior's candidate shapes):
known to fail, known to pass, or open.  The planner holds that knowledge as
externals (``checks.lp``, ``knowledge.lp``), so no knowledge is ever
re-grounded; what is decided when the planner is built (shapes given from an
earlier look, the prior's candidates) is settled into facts, as PRE's checks
are, and only the open bases keep externals.  Within each horizon:

1. **The cheapest candidate.**  Solve with ``#minimize`` over the unknown
   objects that a plan's open checks need: a plan needing the fewest new
   queries, every check known to fail excluded.  None: every plan of the
   horizon is refuted, so go to the next horizon.
2. **Free plans.**  When the cheapest needs no query, it is feasible: return
   it; then solve with every open check forbidden (``decided_only``): each
   plan found is feasible with no new query.  Return them all (up to the
   target), block them, and go to 1.
3. **Fail-first.**  Otherwise ask for the candidate's unknown object most
   likely to refute it; after every answer re-decide every check of the
   candidate, and ask again only while one is still open.  Proven, the
   candidate is returned as in 2 (no second search for it); refuted, the
   new knowledge goes to the planner and the loop returns to 1.

INT returns no infeasible plan (every returned plan has all its checks
decided to pass), shortest plans first (a horizon is left only when every
plan of it is refuted), and, enumerated to the end, the same plans as PRE.
Queries are asked from this thread only, between solver calls.  When the
answers show a goal part that cannot bear the goal's parts above it
(:func:`seeplan.world.lower_bound.unreachable_goals`), no plan exists at any
horizon, and INT stops there rather than refute each one.
"""

from __future__ import annotations

from seeplan.feasibility.oracle import Oracle
from seeplan.planning.anytime import Outcome, anytime
from seeplan.planning.knowing import KnowledgePlanner
from seeplan.planning.levers import allow_idle
from seeplan.strategies.base import Options, Run, StrategyResult
from seeplan.world.lower_bound import in_the_way, lower_bound, unreachable_goals
from seeplan.world.task import Plan, Problem

# Proving a candidate the cheapest may stall where refuting every cheaper plan
# is hard (12 objects and more); after this many conflicts INT takes the best
# candidate found so far.  Its plans stay exact (every check decided before a
# plan is returned); only its query count may exceed the least.
STALL_CONFLICTS = 500


def _ask_until_decided(kp: KnowledgePlanner, candidate: Plan) -> bool:
    """Ask fail-first until no check of ``candidate`` is open (True: it is
    proven), or one fails (False)."""
    kn = kp.knowledge
    if not kp.open_checks(candidate):
        raise RuntimeError(f"INT: the candidate {candidate.moves} has no open check; "
                           "the encoding's checks and seeplan.world.checks disagree")
    while True:
        pending = kp.open_checks(candidate)
        if not pending:
            return True
        kn.oracle.shape(kn.fail_first(pending, kp.rank, in_the_way(kp.problem)))
        if any(kn.decide(c) is True for c in pending):
            return False


def _free_plans(ctx: Run, kp: KnowledgePlanner, h: int) -> None:
    """Return every plan of horizon ``h`` whose checks are all decided to
    pass (up to the target), then block them."""
    free = []
    models = kp.solve(h, ctx.deadline, decided_only=True)
    for plan in models:
        ctx.feasible(plan)
        free.append(plan)
        if ctx.enough():
            break
    models.close()
    if not ctx.enough():
        for plan in free:
            kp.block(plan)


def _proven(ctx: Run, kp: KnowledgePlanner, h: int, give_up: int | None = None) -> Plan | Outcome:
    """The cheapest candidate of horizon ``h``, asked fail-first until proven
    (returned), or the outcome: refuted (every plan of ``h`` is; of ``h`` steps
    or fewer with idle steps allowed), unknown (``give_up`` conflicts, or the
    deadline, came first)."""
    planner = kp.planner
    while True:
        kp.sync()
        found = kp.best(h, ctx.deadline, STALL_CONFLICTS, give_up)
        if found is None:
            return Outcome.REFUTED if planner.exhausted and not planner.interrupted else Outcome.UNKNOWN
        candidate, new_queries, _ = found
        if new_queries:
            if not _ask_until_decided(kp, candidate):  # refuted: look again
                continue
            kp.sync()
        return candidate  # feasible (already, or by what was just asked)


def run(problem: Problem, oracle: Oracle, options: Options) -> StrategyResult:
    ctx = Run("int", problem, oracle, options)
    kp = KnowledgePlanner(problem, ctx.knowledge, options.seed, options.levers, settle=True)
    planner = kp.planner
    if ctx.result.anytime is not None:
        allow_idle(planner, True)  # a horizon holds every shorter plan too
        search = lambda h, conflicts: _proven(ctx, kp, h, conflicts)  # noqa: E731
        for plan in anytime(search, planner.first_horizon, options.steps(problem), lambda: ctx.deadline.expired,
                            ctx.result.anytime):
            ctx.feasible(plan)
        return ctx.finish(planner.solver_calls, planner.interrupted, planner)
    h = built = planner.first_horizon
    while h <= options.steps(problem):
        if unreachable_goals(problem, ctx.knowledge.decide):  # an answer made a goal impossible
            break
        now = _bound_now(problem, ctx) if options.levers else 0
        if now > built:  # an answer showed a blocker that every plan must move (the bound's rules 5 and 7)
            kp, built = _rebuilt(kp, problem, ctx, options), now
            planner = kp.planner
            h = max(h, now)
            continue
        while not ctx.enough() and not planner.interrupted:
            candidate = _proven(ctx, kp, h)
            if not isinstance(candidate, Plan):  # every plan of this horizon is refuted (or time is up)
                break
            ctx.feasible(candidate)
            if ctx.enough():
                break
            kp.block(candidate)  # then every other such plan, and look again
            _free_plans(ctx, kp, h)
        if ctx.enough() or planner.interrupted:
            break
        h += 1
    return ctx.finish(planner.solver_calls, planner.interrupted, planner)


def _bound_now(problem: Problem, ctx: Run) -> int:
    """The lower bound under what is known now (its rules 5 to 7: the checks known to fail so far)."""
    return lower_bound(problem, ctx.knowledge.fails)


def _rebuilt(kp: KnowledgePlanner, problem: Problem, ctx: Run, options: Options) -> KnowledgePlanner:
    """A planner whose bound (and lever 4's moves) holds what was learnt since ``kp``'s was
    grounded: an answer showed an object that every plan must move out of the way.  The times
    and calls of the one it replaces carry over."""
    old = kp.planner
    new = KnowledgePlanner(problem, ctx.knowledge, options.seed, options.levers, settle=True)
    new.planner.ground_time += old.ground_time
    new.planner.solve_time += old.solve_time
    new.planner.solver_calls += old.solver_calls
    return new
