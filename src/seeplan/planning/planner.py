"""Multi-shot incremental planning with clingo, shortest plans first.

One :class:`Planner` owns one ``clingo.Control`` for one problem.  It grounds
``step(h)``, ``state(h)`` and ``check(h)`` horizon by horizon and switches the
goal test on with the external ``query(h)``.  With one action per step the
horizon is the plan length, so the first satisfiable horizon gives the
shortest plans and plans of different horizons never repeat.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Generator, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from typing import Any

import clingo
from clingo import Function, Number, Symbol, ast

from seeplan.planning.anytime import Outcome
from seeplan.planning.decode import decode_checks, decode_plan, move_literals
from seeplan.planning.facts import failing_check_atoms, problem_facts
from seeplan.planning.levers import anytime_lever_plans, lever_plans, spare_facts
from seeplan.planning.status import Status, status_of
from seeplan.world.checks import Check, truth
from seeplan.world.lower_bound import Known, lower_bound
from seeplan.world.shapes import Shape
from seeplan.world.task import Plan, Problem

ENCODINGS = ("base.lp", "state.lp", "actions.lp", "checks.lp", "goal.lp")



def encoding_text(extra: Iterable[str] = ()) -> str:
    """The domain encoding (the ``.lp`` files shipped with the package), and
    any ``extra`` encoding files (``knowledge.lp`` for INT)."""
    return "\n".join(read_encoding(f) for f in (*ENCODINGS, *extra))


@lru_cache(maxsize=None)
def read_encoding(name: str) -> str:
    """One ``.lp`` file shipped with the package (read once per process)."""
    return resources.files("seeplan.planning").joinpath("encodings", name).read_text(encoding="utf-8")


@lru_cache(maxsize=None)
def parsed_encoding(extra: tuple[str, ...] = ()) -> tuple[ast.AST, ...]:
    """:func:`encoding_text` parsed once per process: a planner adds the
    statements, which costs a third of parsing the text again."""
    statements: list[ast.AST] = []
    ast.parse_string(encoding_text(extra), statements.append)
    return tuple(statements)


_AST_LOCK = threading.Lock()
"""clingo's parsed statements are shared by every planner of the process: two threads adding them
at once (two plans in parallel) corrupted them (clingo: "invalid ast: term expected", then every
later planner of that process failed), so one thread at a time parses or adds them."""

QUIET = ("--warn=no-atom-undefined", "--warn=no-operation-undefined")
"""clingo's informational messages dropped (atoms of later horizons are undefined when a part is
grounded) by its own options, not by a Python logger: clingo calls a logger where an exception
cannot pass, so a Ctrl-C whose handler ran inside one ended the process with clingo's PANIC."""


class Deadline:
    """A wall-clock deadline; ``None`` seconds means none."""

    def __init__(self, seconds: float | None) -> None:
        self.end = None if seconds is None else time.monotonic() + seconds

    def remaining(self) -> float | None:
        return None if self.end is None else max(0.0, self.end - time.monotonic())

    @property
    def expired(self) -> bool:
        return self.end is not None and time.monotonic() >= self.end


class Planner:
    """Incremental clingo planner for one problem."""

    def __init__(
        self,
        problem: Problem,
        *,
        seed: int = 0,
        extra: Iterable[str] = (),
        levers: bool = True,
        facts: str = "",
        known: Known | None = None,
        settled: Sequence[Symbol] | None = None,
        still_open: Sequence[Symbol] = (),
    ) -> None:
        """``extra``: encoding files beside the domain's; ``facts``: more
        ASP text for the base program (grounded with it, once);
        ``known``: the check bases known to fail, for the lower bound (its
        rules 5 to 7: only for a search that respects the checks);
        ``settled``: every check decided before the search, these the externals of the bases that
        fail (none: the checks ignored). They become facts and no check external is declared, so a
        check that passes grounds nothing (NONE, PRE, FILT; the same plans as assigning them);
        ``still_open``, with ``settled``: the bases not decided yet, whose externals stay (INT's,
        :class:`~seeplan.planning.knowing.KnowledgePlanner`: the rest were decided when it was built)."""
        self.problem = problem
        self.levers = levers
        self.settled = None if settled is None or still_open else tuple(settled)
        if settled is not None:
            facts = ("settled.\n" + "".join(f"{a}.\n" for a in settled)
                     + "".join(f"open_basis({a}).\n" for a in still_open) + facts)
        if problem.check_model.levels:  # raised neighbours measured: each part's level (levels.lp)
            extra = (*extra, "levels.lp")
        if levers:
            extra = (*extra, "levers.lp")
        # no plan is shorter (seeplan.world.lower_bound): with levers, no shorter horizon is searched
        self.first_horizon = lower_bound(problem, known) if levers else 0
        self.solver_calls = 0
        self.interrupted = False
        self.exhausted = False  # the last search ended by itself, not by a conflict limit
        self._blocks = 0
        self._atoms: dict = {}  # each plan atom's reading, decoded once (decode_plan)
        self.last_cost: list[int] = []
        args = ["0", f"--seed={seed}", "--opt-mode=ignore", "--sign-def=rnd", "--rand-freq=0.05"]  # random signs, seeded
        self.ctl = clingo.Control([*args, *QUIET, "--heuristic=Domain"] if levers else [*args, *QUIET])
        with _AST_LOCK, ast.ProgramBuilder(self.ctl) as builder:
            for statement in parsed_encoding(tuple(extra)):
                builder.add(statement)
        self.ctl.add("base", [], problem_facts(problem, known) + facts)
        if levers:
            self.ctl.add("base", [], spare_facts(problem))
        # the goal test (check/1; nothing else reads query/1) of a horizon below
        # the first is grounded only when that horizon is solved
        self._tested: set[int] = set()
        start = time.perf_counter()
        self.ctl.ground([("base", []), ("state", [Number(0)]), *self._test(0)])
        self.horizon = 0
        self.ground_time = time.perf_counter() - start  # seconds spent grounding, in total
        self.solve_time = 0.0  # seconds spent searching, in total

    def ground_size(self) -> int:
        """Atoms in the ground program so far (clingo's symbolic atoms)."""
        return len(self.ctl.symbolic_atoms)

    def extend(self, h: int) -> None:
        """Ground the program up to horizon ``h``."""
        start = time.perf_counter()
        while self.horizon < h:
            self.horizon += 1
            t = Number(self.horizon)
            self.ctl.ground([("step", [t]), ("state", [t]), *self._test(self.horizon)])
        self.ground_time += time.perf_counter() - start

    def _test(self, h: int, solved: bool = False) -> list[tuple[str, list[Symbol]]]:
        """The goal test of horizon ``h`` to ground now, if it is not yet:
        none below the first horizon unless that horizon is ``solved``."""
        if h in self._tested or (h < self.first_horizon and not solved):
            return []
        self._tested.add(h)
        return [("check", [Number(h)])]

    def _horizon_on(self, h: int) -> None:
        """Solve for plans of exactly ``h`` steps: the goal test at ``h``, the
        steps up to ``h`` on and any grounded beyond it off."""
        self.extend(h)
        test = self._test(h, solved=True)
        if test:  # a horizon below the first (search control never solves one; a caller may)
            start = time.perf_counter()
            self.ctl.ground(test)
            self.ground_time += time.perf_counter() - start
        for k in self._tested:
            self.ctl.assign_external(Function("query", [Number(k)]), k == h)
        for k in range(1, self.horizon + 1):
            self.ctl.assign_external(Function("step_on", [Number(k)]), k <= h)

    def assign(self, atoms: Iterable[Symbol], value: bool = True) -> None:
        """Assign check externals (e.g. ``unstackable(...)`` true when it fails)."""
        for a in atoms:
            self.ctl.assign_external(a, value)

    def assign_each(self, values: Iterable[tuple[Symbol, bool]]) -> None:
        """Assign externals, each to its own value."""
        for a, v in values:
            self.ctl.assign_external(a, v)

    def block(self, plan: Plan) -> None:
        """Forbid ``plan`` from now on (an integrity constraint over its moves;
        the empty plan: the goal test at horizon 0)."""
        self.extend(len(plan))
        body = ", ".join(move_literals(m, t + 1) for t, m in enumerate(plan.moves)) or "query(0)"
        self._blocks += 1
        name = f"block_{self._blocks}"
        self.ctl.add(name, [], f":- {body}.")
        self.ctl.ground([(name, [])])

    def _models(self, h: int, deadline: Deadline | None, atoms: bool,
                assumptions: Iterable[tuple[Symbol, bool]] = ()) -> Generator[list[Symbol], None, None]:
        """The symbols of each model at horizon ``h`` (shown, or all atoms);
        ``last_cost`` holds the cost of the model last yielded."""
        self._horizon_on(h)
        self.solver_calls += 1
        self.interrupted = False
        self.exhausted = False
        deadline = deadline or Deadline(None)
        with self.ctl.solve(yield_=True, async_=True, assumptions=list(assumptions)) as handle:
            while True:
                start = time.perf_counter()
                handle.resume()
                try:
                    done = handle.wait(deadline.remaining())
                    while not done and not deadline.expired:  # woken early (a signal): the deadline decides
                        done = handle.wait(deadline.remaining())
                except BaseException:  # Ctrl-C's handler raised while the search waited: stop the search
                    self.ctl.interrupt()
                    raise
                self.solve_time += time.perf_counter() - start
                if not done:
                    handle.cancel()
                    self.interrupted = True
                    return
                model = handle.model()
                if model is None:
                    self.exhausted = handle.get().exhausted  # False: a conflict limit ended the search
                    return
                self.last_cost = list(model.cost)
                yield model.symbols(atoms=True) if atoms else model.symbols(shown=True)

    def solve(self, h: int, deadline: Deadline | None = None) -> Generator[Plan, None, None]:
        """Enumerate the plans of length exactly ``h``; leaving the iterator
        early stops the search.  Sets ``interrupted`` when the deadline expired."""
        for symbols in self._models(h, deadline, atoms=False):
            yield decode_plan(symbols, self._atoms)

    def attempt(self, h: int, conflicts: int, deadline: Deadline | None = None) -> Plan | Outcome:
        """A plan of ``h`` steps (or fewer, with idle steps allowed: levers'
        ``allow_idle``) found within ``conflicts`` conflicts, or the outcome:
        refuted (no such plan), unknown (the budget or the deadline ran out first)."""
        conf: Any = self.ctl.configuration.solve
        conf.solve_limit = str(conflicts)
        try:
            models = self.solve(h, deadline)
            plan = next(models, None)
            models.close()
        finally:
            conf.solve_limit = "umax,umax"
        if plan is not None:
            return plan
        return Outcome.REFUTED if self.exhausted and not self.interrupted else Outcome.UNKNOWN

    def core(self, h: int, assumptions: list[tuple[Symbol, bool]]) -> list[tuple[Symbol, bool]] | None:
        """None when a plan of length ``h`` exists under the assumptions, else
        an unsatisfiable core: the assumptions that rule every such plan out."""
        self._horizon_on(h)
        self.solver_calls += 1
        by_literal = {}
        for sym, value in assumptions:
            self.ctl.assign_external(sym, None)  # free: an assumption on an unassigned external acts as false
            atom = self.ctl.symbolic_atoms[sym]
            if atom is not None:
                by_literal[atom.literal if value else -atom.literal] = (sym, value)
        with self.ctl.solve(yield_=True, assumptions=list(assumptions)) as handle:
            for _ in handle:
                return None  # a plan exists: no need to enumerate
            return [by_literal[lit] for lit in handle.core() if lit in by_literal]

    def solve_checked(
        self, h: int, deadline: Deadline | None = None
    ) -> Iterator[tuple[Plan, list[tuple[int, Check]]]]:
        """Like :meth:`solve`, with the checks each plan's model makes true."""
        for symbols in self._models(h, deadline, atoms=True):
            yield decode_plan(symbols), decode_checks(symbols)

    def best(self, h: int, deadline: Deadline | None = None, conflicts: int | None = None,
             give_up: int | None = None) -> tuple[Plan, int, bool] | None:
        """A plan of length ``h`` optimal under the program's ``#minimize``,
        its cost (of the highest priority), and whether that optimum is proven (None when there is no
        plan, or the deadline expired first).  ``conflicts``: stop proving
        the optimum after that many conflicts and return the best plan so
        far, unproven.  When the limit finds none: with ``give_up``, the limit
        doubles up to ``give_up`` conflicts (then None, with ``exhausted``
        false); without, the first plan at any cost, then bettered within the
        limit (:meth:`_first_then_improved`)."""
        found = self.best_symbols(h, deadline, conflicts, give_up)
        return None if found is None else (decode_plan(found[0]), found[1], found[2])

    def best_symbols(self, h: int, deadline: Deadline | None = None, conflicts: int | None = None,
                     give_up: int | None = None) -> tuple[list[Symbol], int, bool] | None:
        """Like :meth:`best`, with the optimal model's shown symbols."""
        solve_conf: Any = self.ctl.configuration.solve
        solve_conf.opt_mode = "opt"
        try:
            while True:
                solve_conf.solve_limit = "umax,umax" if conflicts is None else str(conflicts)
                found = self._improved(h, deadline)
                if found is not None or self.interrupted:
                    return found
                if self.exhausted or conflicts is None or (give_up is not None and conflicts >= give_up):
                    return None
                if give_up is None:  # no plan within the limit: the first one at any cost, then improve it
                    return self._first_then_improved(h, deadline, conflicts)
                conflicts *= 2
        finally:
            solve_conf.opt_mode = "ignore"
            solve_conf.solve_limit = "umax,umax"

    def _improved(self, h: int, deadline: Deadline | None) -> tuple[list[Symbol], int, bool] | None:
        """The last model of one optimising search (each better than the one before), its first
        priority's cost, and whether the search proved it optimal; None when it found none."""
        last, cost = None, 0
        models = self._models(h, deadline, atoms=False)
        try:
            for symbols in models:
                if not self.last_cost:  # nothing to minimise (every check settled): any model is optimal,
                    return symbols, 0, True  # and an optimising search would enumerate them all
                last, cost = symbols, self.last_cost[0]
        finally:
            models.close()
        return None if last is None or self.interrupted else (last, cost, self.exhausted)

    def _first_then_improved(self, h: int, deadline: Deadline | None,
                             conflicts: int) -> tuple[list[Symbol], int, bool] | None:
        """A plan of ``h`` found with no conflict limit, then bettered within ``conflicts``
        conflicts by a search bounded below its cost (clingo's ``opt,<bound>``): doubling a limit
        that finds no plan at all repeats the same search (seconds each at 20 objects)."""
        solve_conf: Any = self.ctl.configuration.solve
        solve_conf.solve_limit = "umax,umax"
        models = self._models(h, deadline, atoms=False)
        first = next(models, None)
        models.close()
        if first is None or self.interrupted:
            return None
        cost = self.last_cost[0] if self.last_cost else 0
        if cost == 0:
            return first, 0, True  # (costs are counts: none is lower)
        solve_conf.opt_mode = f"opt,{cost - 1}"
        solve_conf.solve_limit = str(conflicts)
        better = self._improved(h, deadline)
        if better is not None or self.interrupted:
            return better
        return first, cost, self.exhausted  # none better: proven when that search ended


@dataclass
class SearchResult:
    """What ``plan_problem`` found."""

    status: Status
    plans: list[Plan] = field(default_factory=list)
    solver_calls: int = 0
    time_s: float = 0.0


def decided_plans(planner: Planner, n_plans: int, max_steps: int, deadline: Deadline,
                  anytime: Any = None) -> Iterator[Plan]:
    """The plans of a problem whose checks are all decided (a ``settled`` planner): NONE's,
    PRE's and :func:`plan_problem`'s one search.  Shortest first, up to ``n_plans``;
    with an ``anytime`` trace (:class:`seeplan.planning.anytime.Trace`), each
    plan shorter than the last.  Levers 2 and 3 apply when no check fails
    (and, lever 2, no goal names an orientation)."""
    assert planner.settled is not None, "decided_plans needs a planner whose checks are settled"
    failing = planner.settled
    orient_free = not failing and not planner.problem.goal.orientation
    if anytime is not None:
        return anytime_lever_plans(planner, max_steps, deadline, orient_free, not failing, anytime)
    return lever_plans(planner, n_plans, max_steps, deadline, orient_free, not failing)


def enumerate_plans(
    planner: Planner,
    n_plans: int,
    max_steps: int,
    deadline: Deadline,
    orient_free: bool = False,
    cells_free: bool = False,
) -> Iterator[Plan]:
    """Up to ``n_plans`` plans, shortest first, up to ``max_steps`` steps.
    A planner with levers uses them (:mod:`seeplan.planning.levers`);
    ``orient_free``: no check fails and no goal names an orientation;
    ``cells_free``: no check fails."""
    yield from lever_plans(planner, n_plans, max_steps, deadline, orient_free, cells_free)


def plan_problem(
    problem: Problem,
    shapes: Mapping[str, Shape] | None = None,
    *,
    n_plans: int = 1,
    max_steps: int | None = None,
    timeout: float | None = None,
    seed: int = 0,
) -> SearchResult:
    """Shortest plans for ``problem``, with the checks decided by ``shapes``
    (every object's), or ignored when ``shapes`` is None."""
    start = time.monotonic()
    deadline = Deadline(timeout)
    failing = []
    if shapes is not None:
        failing = failing_check_atoms(truth(shapes.__getitem__, problem.thresholds), problem.objects,
                                      model=problem.check_model)
    planner = Planner(problem, seed=seed, settled=failing)
    steps = problem.max_steps if max_steps is None else max_steps
    plans = list(decided_plans(planner, n_plans, steps, deadline))
    status = status_of(bool(plans), planner.interrupted)
    return SearchResult(status, plans, planner.solver_calls, time.monotonic() - start)
