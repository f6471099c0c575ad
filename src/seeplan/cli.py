"""The command line: the only place that parses arguments and prints."""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from enum import Enum
from pathlib import Path
from typing import Annotated, NoReturn

import typer

from rich.console import Console

from seeplan.feasibility.oracle import GroundTruth, Oracle
from seeplan.planning.planner import Status
from seeplan.strategies import STRATEGIES, Options, StrategyResult
from seeplan.world.loader import InstanceError, load_problem
from seeplan.world.shapes import Orientation
from seeplan.world.task import Move, Plan, Problem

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


@app.command()
def plan(
    instance: Annotated[str, typer.Argument(help="instance file (YAML/JSON) or packaged name")],
    strategy: Annotated[
        StrategyName | None,
        typer.Option(help="how perception is integrated (default: pre, i.e. --checks all)"),
    ] = None,
    checks: Annotated[
        ChecksMode | None,
        typer.Option(help="shorthand: all = --strategy pre, none = --strategy none"),
    ] = None,
    restart: Annotated[
        bool, typer.Option(help="repl only: a new clingo Control per replanning")
    ] = False,
    plans: Annotated[int, typer.Option(min=1, help="number of feasible plans wanted")] = 1,
    max_steps: Annotated[
        int | None, typer.Option(min=0, help="longest plan (default: the instance's max_steps)")
    ] = None,
    timeout: Annotated[float | None, typer.Option(min=0.0, help="wall-clock limit, seconds")] = None,
    seed: Annotated[int, typer.Option(min=0, help="solver seed")] = 0,
    query_latency: Annotated[
        float, typer.Option(min=0.0, help="seconds each perception query sleeps")
    ] = 0.0,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Find the shortest plans for INSTANCE."""
    if strategy is not None and checks is not None:
        _fail("give either --strategy or --checks, not both")
    if restart and strategy is not StrategyName.repl:
        _fail("--restart applies to --strategy repl only")
    name = strategy.value if strategy else ("none" if checks is ChecksMode.none else "pre")
    problem = _load(instance)
    oracle = Oracle(GroundTruth(problem.shapes, latency=query_latency))
    options = Options(
        n_plans=plans, max_steps=max_steps, timeout=timeout, seed=seed, restart=restart
    )
    result = _run_with_progress(name, problem, oracle, options, quiet=as_json)
    _print_result(problem, result, as_json)
    raise typer.Exit(EXIT_SOLVED if result.status is Status.SOLVED else EXIT_UNSOLVED)


def _plan_from_json(path: Path, index: int) -> Plan:
    """Plan ``index`` of a ``seeplan plan --json`` output file."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        steps = data["plans"][index]["steps"]
        moves = tuple(Move(s["object"], s["to"], Orientation(s["orientation"])) for s in steps)
    except OSError as e:
        _fail(f"{path}: cannot read: {e.strerror}")
    except (ValueError, KeyError, IndexError, TypeError) as e:
        _fail(f"{path}: plans.{index}: not a plan of `seeplan plan --json` output ({e})")
    return Plan(moves)


@app.command()
def render(
    instance: Annotated[str, typer.Argument(help="instance file (YAML/JSON) or packaged name")],
    out: Annotated[Path, typer.Option("-o", "--out", help="scene folder to write")],
    seed: Annotated[int, typer.Option(min=0, help="placement and noise seed")] = 0,
    ideal: Annotated[bool, typer.Option(help="switch every sensor effect off")] = False,
    after: Annotated[
        Path | None, typer.Option(help="render the state after a plan (a `seeplan plan --json` file)")
    ] = None,
    plan_index: Annotated[int, typer.Option(min=0, help="which plan of --after")] = 0,
) -> None:
    """Render INSTANCE as the robot's Kinect sees it into a scene folder."""
    from seeplan.planning.validate import final_state, validate_plan
    from seeplan.scenes.scene import render_to_folder

    problem = _load(instance)
    state, label = None, "initial state"
    if after is not None:
        plan_ = _plan_from_json(after, plan_index)
        verdict = validate_plan(problem, plan_, checks=False)
        if not verdict:
            _fail(f"{after}: plans.{plan_index} does not run on {problem.name}: {verdict}")
        state, label = final_state(problem, plan_), f"after plan {plan_index} of {after.name}"
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".seeplan-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        _fail(f"{out}: cannot write the scene folder: {e.strerror}")
    elapsed = render_to_folder(problem, out, state=state, seed=seed, ideal=ideal, label=label)
    typer.echo(str(out))
    typer.echo(f"rendered {problem.name} ({label}, seed {seed}) in {elapsed:.2f} s", err=True)


@app.command()
def perceive(
    scene: Annotated[Path, typer.Argument(help="scene folder, or a .pcd/.ply point cloud")],
    task: Annotated[Path | None, typer.Option(help="task file naming the task objects")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    image: Annotated[Path | None, typer.Option(help="write an overlay PNG here")] = None,
    as_instance: Annotated[
        bool, typer.Option("--as-instance", help="print the perceived initial state as an instance file")
    ] = False,
) -> None:
    """Bottom-up perception: find, place and name the objects of one frame."""
    from seeplan.perception.associate import load_task
    from seeplan.perception.io import PerceptionError, read_input
    from seeplan.perception.perceive import perceive as run_perception
    from seeplan.perception.perceive import to_problem

    try:
        spec = load_task(task) if task is not None else None
        cloud = read_input(scene)
        result = run_perception(cloud, spec)
        problem = None
        if as_instance:
            if spec is None:
                _fail("--as-instance needs --task (the goal and the task objects)")
            problem = to_problem(result, spec, str(scene))
    except (PerceptionError, InstanceError) as e:
        _fail(str(e))
    if image is not None:
        from seeplan.perception.overlay import draw

        try:
            draw(result, image)
        except OSError as e:
            _fail(f"{image}: cannot write the image: {e.strerror}")
    if problem is not None:
        import yaml

        from seeplan.world.loader import problem_to_dict

        typer.echo(yaml.safe_dump(problem_to_dict(problem), sort_keys=False).rstrip())
    elif as_json:
        typer.echo(json.dumps(result.to_json(), indent=2))
    else:
        for b in result.objects:
            where = b.cell or f"({b.centroid[0]:.3f}, {b.centroid[1]:.3f})"
            typer.echo(f"{b.name}: {where} {b.orientation.value}  height {b.height * 1000:.0f} mm, "
                       f"extents {b.extents[0] * 1000:.0f}x{b.extents[1] * 1000:.0f} mm, {b.points} points")
        for b, why in result.partial:
            typer.echo(f"partial: {b.points} points ({why})")
    for msg in result.ambiguous:
        typer.echo(f"ambiguous: {msg}", err=True)
    typer.echo(f"{len(result.objects)} objects, {len(result.partial)} partial in {result.time_s:.2f} s",
               err=True)


@app.command("instances")
def instances() -> None:
    """List the packaged instances."""
    from seeplan.world.loader import packaged_instances

    for name in packaged_instances():
        typer.echo(name)


def main() -> None:  # pragma: no cover
    sys.exit(app())
