"""`seeplan plan`: shortest plans for an instance or a perceived scene, under any strategy."""

from __future__ import annotations

import json
from contextlib import contextmanager
from dataclasses import replace
from enum import Enum
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from seeplan.cli import common
from seeplan.cli.guard import armed, emit_json, hard_timeout
from seeplan.feasibility.priors import simple_prior
from seeplan.planning.status import Status
from seeplan.strategies import Options, StrategyResult
from seeplan.world.task import Problem


def _print_result(problem: Problem, r: StrategyResult, as_json: bool, explain: bool = False) -> None:
    from seeplan.api import PlanResult  # lazy: a command loads its machinery only when it runs

    explanation = common._explanation(problem, r) if explain else None
    if as_json:
        emit_json(json.dumps(PlanResult(problem, r, explanation).to_json(), indent=2))
        return
    if r.plans:
        typer.echo("\n\n".join(str(jp.plan) if jp.plan.moves else "(empty plan)" for jp in r.plans))
    for line in common._why_lines(r):  # stdout is the plans alone; the rest is said on stderr, as `solve` does
        typer.echo(line, err=True)
    if explanation is not None:
        typer.echo(explanation["text"])
    typer.echo(common._summary(problem, r), err=True)


@contextmanager
def _progress(strategy: str, name: str, quiet: bool):
    """A live line of the run's progress on a terminal; yields the callback (None when quiet)."""
    console = Console(stderr=True)
    if quiet or not console.is_terminal:
        yield None
        return
    with console.status(f"{strategy}: planning {name}") as status:

        def tick(r: StrategyResult) -> None:
            status.update(f"{strategy}: {r.feasible_plans} feasible, {r.infeasible_plans} infeasible plans, "
                          f"{r.perception_queries} queries")

        yield tick


class PlannerName(str, Enum):
    clingo = "clingo"
    fd = "fd"
    symk = "symk"


@common.app.command()
def plan(
    instance: Annotated[str, typer.Argument(help="instance file (YAML/JSON) or packaged name")],
    strategy: Annotated[
        common.StrategyName | None,
        typer.Option(help="how perception is integrated (default: int; pre with --planner fd|symk)"),
    ] = None,
    checks: Annotated[
        common.ChecksMode | None,
        typer.Option(help="shorthand: all = --strategy pre (every check decided first), none = --strategy none "
                          "(checks ignored); every strategy but none decides the checks"),
    ] = None,
    restart: Annotated[
        bool, typer.Option(help="repl only: a new clingo Control per replanning")
    ] = False,
    plans: Annotated[int, typer.Option(min=1, max=10**7, help="number of feasible plans wanted, 1..10^7")] = 1,
    max_steps: Annotated[
        int | None, typer.Option(min=0, max=50, help="longest plan, 0..50 (default: the instance's max_steps)")
    ] = None,
    timeout: common.TimeoutOption = None,
    seed: common.SeedOption = 0,
    prior: Annotated[common.PriorName, typer.Option(help=common.PRIOR_HELP)] = common.PriorName.catalogue,
    query_latency: Annotated[
        float, typer.Option(min=0.0, max=3600.0, help="seconds each ground-truth query sleeps, 0..3600")
    ] = 0.0,
    task: Annotated[
        Path | None, typer.Option(help="task file, when INSTANCE is a scene folder")
    ] = None,
    rejected: Annotated[int | None, typer.Option(min=0, max=10**6, help=common.REJECTED_HELP)] = None,
    explain: Annotated[bool, typer.Option(help=common.EXPLAIN_HELP)] = False,
    as_json: common.JsonOption = False,
    planner: Annotated[PlannerName, typer.Option(
        help="clingo (every strategy), or a PDDL peer through unified-planning: fd (Fast Downward, A* "
             "with LM-cut, one shortest plan), symk (SymK top-k, --plans N); peers take none and pre (and filt with symk)")
    ] = PlannerName.clingo,
    catalogue: common.CatalogueOption = None,
    stability: common.StabilityOption = "physics",
    reach: Annotated[str | None, typer.Option(
        "--reach", help="what decides a reach check: physics (the hand in MuJoCo, `physics reach`), rule "
                        "(the paper's 60 mm), or FILE (a reach.json); default physics")] = None,
    levers: common.LeversOption = common.LeversName.default,
    anytime: common.AnytimeOption = False,
) -> None:
    """Shortest plans for an instance, recognising only what the checks need.

    INSTANCE is a packaged name (`seeplan instances`), an instance file (YAML/JSON), or a scene
    folder of `seeplan render`, whose shapes are then recognised on demand.  Exit 0 with a plan,
    1 with none, 2 on bad input.

    \b
    Examples:
      seeplan plan instance3
      seeplan plan instance3 --strategy pre --json
      seeplan plan my_task.yaml --plans 5 --explain"""
    cat = common._catalogue(catalogue)
    rel = common._stability(stability, cat)
    reach_rel = common._reach(reach or ("physics" if planner is PlannerName.clingo else "rule"), cat)
    if strategy is not None and checks is not None:
        common._fail("give either --strategy or --checks, not both")
    if restart and strategy is not common.StrategyName.repl:
        common._fail("--restart applies to --strategy repl only")
    name = (strategy.value if strategy else "none" if checks is common.ChecksMode.none
            else "pre" if checks is common.ChecksMode.all or planner is not PlannerName.clingo else "int")
    if rejected is not None and name in ("pre", "int"):
        common._fail(f"--rejected applies to filt, repl and none: {name} returns only feasible plans and rejects none")
    rejected = 20 if rejected is None else rejected
    common._check_anytime(anytime, name, plans, planner.value)
    options = Options(
        n_plans=plans, max_steps=max_steps, timeout=timeout, seed=seed, restart=restart, rejected=rejected,
        planner=planner.value, levers=levers is common.LeversName.default, anytime=anytime,
    )
    _check_planner(name, options)
    if Path(instance).is_dir():  # a perceived scene: the end-to-end pipeline, recognition on demand
        from seeplan.api import StageError, solve_scene  # lazy: the API loads clingo and Open3D

        if query_latency:
            common._fail("--query-latency applies to instance files (the ground-truth oracle); "
                  "a scene's objects are recognised, at recognition's own cost")
        try:
            solved = solve_scene(Path(instance), task, name, options, prior=prior.value,
                                 db_loader=armed(common._model_db, timeout, "plan", as_json),
                                 catalogue=cat, stability=rel, reach=reach_rel)
        except StageError as e:
            common._fail(str(e))
        _print_result(solved.planned, solved.result, as_json, explain)
        raise typer.Exit(common.EXIT_SOLVED if solved.result.status is Status.SOLVED else common.EXIT_UNSOLVED)
    if task is not None:
        common._fail("--task applies to a scene folder, not to an instance file")
    if prior is common.PriorName.extents:
        common._fail("--prior extents needs a scene folder (it reads the measured sizes)")
    inst = common._load(instance, cat)
    from seeplan.api import UnknownShapes  # lazy, as every command's: the API loads clingo and Open3D
    from seeplan.api import plan as plan_call

    if options.planner == "clingo":
        hard_timeout(timeout, "plan", as_json)  # planning starts
    else:  # the peer's clock starts after its child's imports; it stops itself at --timeout from then
        from seeplan.planning.peers import START_SLACK_S

        hard_timeout(timeout, f"plan (--planner {options.planner})", as_json, start_s=START_SLACK_S,
                     why="the peer did not stop")
    try:
        with _progress(name, inst.name, quiet=as_json) as tick:
            res = plan_call(inst, name, options=replace(options, prior=simple_prior(prior.value), progress=tick),
                            query_latency=query_latency, stability=rel, reach=reach_rel)
    except UnknownShapes as e:
        common._fail(str(e))
    if res.status is Status.ERROR and not as_json:  # a planner that broke: its one line, not a summary too
        common._fail(f"{options.planner}: {res.result.error}")
    _print_result(res.problem, res.result, as_json, explain)
    if res.status is Status.ERROR:
        common._fail(f"{options.planner}: {res.result.error}")
    raise typer.Exit(common.EXIT_SOLVED if res.status is Status.SOLVED else common.EXIT_UNSOLVED)


def _check_planner(strategy: str, options: Options) -> None:
    """Exit 2 with one line for a lazy strategy on a peer, or a peer not installed."""
    if options.planner == "clingo":
        return
    from seeplan.planning.peers import (  # lazy: a command loads its machinery only when it runs
        PeerUnavailable,
        require,
    )
    from seeplan.strategies.peer import LazyWithPeer, check_peer_strategy

    try:
        check_peer_strategy(strategy, options.planner, options.n_plans)
        require(options.planner)
    except (LazyWithPeer, PeerUnavailable) as e:
        common._fail(str(e))
