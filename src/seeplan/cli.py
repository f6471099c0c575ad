"""The command line: the only place that parses arguments and prints."""

from __future__ import annotations

import json
import sys
from enum import Enum
from typing import Annotated, NoReturn

import typer

from seeplan.planning.planner import PlanResult, Status, plan_problem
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


def _print_result(problem: Problem, result: PlanResult, as_json: bool) -> None:
    if as_json:
        out = {
            "instance": problem.name,
            "status": result.status.value,
            "plans": [p.to_dict() for p in result.plans],
            "stats": {
                "plans": len(result.plans),
                "solver_calls": result.solver_calls,
                "time_s": round(result.time_s, 4),
            },
        }
        typer.echo(json.dumps(out, indent=2))
        return
    if result.plans:
        typer.echo("\n\n".join(str(p) if p.moves else "(empty plan)" for p in result.plans))
    if result.status is not Status.SOLVED:
        typer.echo(f"{problem.name}: {result.status.value}", err=True)


@app.command()
def plan(
    instance: Annotated[str, typer.Argument(help="instance file (YAML/JSON) or packaged name")],
    checks: Annotated[
        ChecksMode, typer.Option(help="all: feasibility checks from the true shapes; none: ignore them")
    ] = ChecksMode.all,
    plans: Annotated[int, typer.Option(min=1, help="number of plans wanted")] = 1,
    max_steps: Annotated[
        int | None, typer.Option(min=0, help="longest plan (default: the instance's max_steps)")
    ] = None,
    timeout: Annotated[float | None, typer.Option(min=0.0, help="wall-clock limit, seconds")] = None,
    seed: Annotated[int, typer.Option(min=0, help="solver seed")] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Find the shortest plans for INSTANCE."""
    problem = _load(instance)
    result = plan_problem(
        problem,
        checks=checks is ChecksMode.all,
        n_plans=plans,
        max_steps=max_steps,
        timeout=timeout,
        seed=seed,
    )
    _print_result(problem, result, as_json)
    raise typer.Exit(EXIT_SOLVED if result.status is Status.SOLVED else EXIT_UNSOLVED)


@app.command("instances")
def instances() -> None:
    """List the packaged instances."""
    from seeplan.world.loader import packaged_instances

    for name in packaged_instances():
        typer.echo(name)


def main() -> None:  # pragma: no cover
    sys.exit(app())
