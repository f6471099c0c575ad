"""Shared pieces of the command line: the app, exit codes, errors, summaries."""

from __future__ import annotations

import json
from dataclasses import replace
from enum import Enum
from pathlib import Path
from typing import NoReturn

import typer
from rich.console import Console

from seeplan.feasibility.oracle import Oracle
from seeplan.strategies import STRATEGIES, Options, StrategyResult
from seeplan.world.loader import InstanceError, load_problem
from seeplan.world.task import Problem

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="seeplan: look only where the plan needs it.",
    pretty_exceptions_enable=False,
)

EXIT_SOLVED, EXIT_UNSOLVED, EXIT_BAD_INPUT = 0, 1, 2


class ChecksMode(str, Enum):
    all = "all"
    none = "none"


def _fail(message: str) -> NoReturn:
    typer.echo(f"seeplan: {message}", err=True)
    raise typer.Exit(EXIT_BAD_INPUT)


def _load(instance: str) -> Problem:
    try:
        return load_problem(instance)
    except InstanceError as e:
        _fail(str(e))


class StrategyName(str, Enum):
    none = "none"
    pre = "pre"
    filt = "filt"
    repl = "repl"
    int = "int"


def _summary(problem: Problem, r: StrategyResult) -> str:
    t = r.stats_dict()["time_s"]
    return (
        f"{problem.name} · {r.strategy}: {r.status.value}; {r.feasible_plans} feasible / "
        f"{r.infeasible_plans} infeasible plans; {r.perception_queries} perception queries; "
        f"{r.solver_calls} solver calls; {t['total']:.3f} s "
        f"(planning {t['planning']:.3f} s, perception {t['perception']:.3f} s)"
    )


def _print_result(problem: Problem, r: StrategyResult, as_json: bool) -> None:
    if as_json:
        out = {
            "instance": problem.name,
            "strategy": r.strategy,
            "status": r.status.value,
            "plans": [p.to_dict() for p in r.plans],
            "stats": r.stats_dict(),
        }
        typer.echo(json.dumps(out, indent=2))
        return
    if r.plans:
        typer.echo("\n\n".join(str(jp.plan) if jp.plan.moves else "(empty plan)" for jp in r.plans))
    bad = [str(i + 1) for i, jp in enumerate(r.plans) if not jp.feasible]
    if bad:
        typer.echo(f"infeasible (by the true shapes): plan {', '.join(bad)}", err=True)
    typer.echo(_summary(problem, r), err=True)


def _run_with_progress(strategy: str, problem: Problem, oracle: Oracle, options: Options, quiet: bool):
    """Run a strategy; on a terminal, show a live line of its progress."""
    console = Console(stderr=True)
    if quiet or not console.is_terminal:
        return STRATEGIES[strategy](problem, oracle, options)
    with console.status(f"{strategy}: planning {problem.name}") as status:

        def tick(r: StrategyResult) -> None:
            status.update(
                f"{strategy}: {r.feasible_plans} feasible, {r.infeasible_plans} infeasible plans, "
                f"{oracle.queries} queries"
            )

        return STRATEGIES[strategy](problem, oracle, replace(options, progress=tick))


def _model_db():
    """The model database; builds it with a progress bar when not cached."""
    from rich.progress import Progress

    from seeplan.perception import models

    db = models.load(models.cache_path())
    if db is not None:
        return db
    with Progress(console=Console(stderr=True), transient=True) as bar:
        job = bar.add_task("building the model database (once)", total=1)

        def tick(i: int, n: int, what: str) -> None:
            bar.update(job, completed=i, total=n, description=f"model database: {what}")

        return models.get(progress=tick)


def _scene_oracle(scene: Path, task: Path | None, strategy: str):
    """A perceived scene's problem and its recognition oracle."""
    from seeplan.feasibility.recognition import RecognitionSource
    from seeplan.perception.io import PerceptionError
    from seeplan.perception.scene import scene_problem

    try:
        sp = scene_problem(scene, task)
    except (PerceptionError, InstanceError) as e:
        _fail(str(e))
    source = RecognitionSource(sp.perception, _model_db())
    problem = sp.problem
    if strategy == "none" and not sp.has_truth:
        # NONE's statistics need shapes: recognise them apart, uncounted.
        judge = RecognitionSource(sp.perception, source.db)
        problem = replace(problem, shapes={o: judge.recognise(o) for o in problem.objects})
    return problem, Oracle(source)
