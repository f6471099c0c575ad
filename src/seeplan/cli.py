"""The command line: the only place that parses arguments and prints."""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from enum import Enum
from pathlib import Path
from typing import Annotated, NoReturn

import numpy as np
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
        float, typer.Option(min=0.0, help="seconds each ground-truth query sleeps")
    ] = 0.0,
    task: Annotated[
        Path | None, typer.Option(help="task file, when INSTANCE is a scene folder")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Find the shortest plans for INSTANCE (an instance file, a packaged
    instance, or a scene folder whose shapes are recognised on demand)."""
    if strategy is not None and checks is not None:
        _fail("give either --strategy or --checks, not both")
    if restart and strategy is not StrategyName.repl:
        _fail("--restart applies to --strategy repl only")
    name = strategy.value if strategy else ("none" if checks is ChecksMode.none else "pre")
    if Path(instance).is_dir():
        problem, oracle = _scene_oracle(Path(instance), task, name)
    else:
        if task is not None:
            _fail("--task applies to a scene folder, not to an instance file")
        problem = _load(instance)
        if problem.unknown_shapes:
            _fail(f"{instance}: shapes unknown for {', '.join(problem.unknown_shapes)}: "
                  "plan from a scene folder to recognise them")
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


@app.command()
def recognize(
    scene: Annotated[Path, typer.Argument(help="scene folder")],
    object_name: Annotated[str | None, typer.Option("--object", help="only this object")] = None,
    task: Annotated[Path | None, typer.Option(help="task file naming the task objects")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Top-down recognition: the shape of each perceived object (or of one)."""
    import time

    from seeplan.feasibility.recognition import RecognitionSource
    from seeplan.perception.associate import load_task
    from seeplan.perception.io import PerceptionError, read_input
    from seeplan.perception.perceive import perceive as run_perception

    start = time.perf_counter()
    try:
        task_path = task or (scene / "task.yaml" if (scene / "task.yaml").is_file() else None)
        spec = load_task(task_path) if task_path else None
        result = run_perception(read_input(scene), spec)
    except (PerceptionError, InstanceError) as e:
        _fail(str(e))
    names = [b.name for b in result.objects]
    if object_name is not None and object_name not in names:
        _fail(f"{scene}: no perceived object {object_name!r} (perceived: {', '.join(names) or 'none'})")
    source = RecognitionSource(result, _model_db())
    rows = []
    for b in result.objects:
        if object_name is not None and b.name != object_name:
            continue
        source.recognise(b.name)
        rec = source.results[b.name]
        rows.append({"name": b.name, **({"cell": b.cell} if b.cell else {}), **rec.to_json()})
        if not as_json:
            ru = f", runner-up {rec.runner_up[0]} {rec.runner_up[1]:.2f}" if rec.runner_up else ""
            ori = f" {rec.orientation.value}" if rec.orientation else ""
            note = f"  ({rec.note})" if rec.note else ""
            typer.echo(f"{b.name} {b.cell or ''}: {rec.shape}{ori} {rec.confidence:.2f}{ru}  "
                       f"{rec.time_s:.2f} s{note}")
    total = time.perf_counter() - start
    if as_json:
        typer.echo(json.dumps({"objects": rows, "time_s": round(total, 4)}, indent=2))
    else:
        typer.echo(f"{len(rows)} objects recognised in {total:.2f} s", err=True)


models_app = typer.Typer(help="The recognition model database.", no_args_is_help=True)
app.add_typer(models_app, name="models")


@models_app.command("build")
def models_build(
    force: Annotated[bool, typer.Option(help="rebuild even when the cache is valid")] = False,
) -> None:
    """Build (or rebuild) the cached model database."""
    from seeplan.perception import models

    if force:
        models.cache_path().unlink(missing_ok=True)
    db = _model_db()
    typer.echo(f"{len(db.views)} reference views of {len(db.shapes())} shapes: {db.path or '(not cached)'}")


@models_app.command("info")
def models_info() -> None:
    """Where the database is cached, its key, and what it holds."""
    from seeplan.perception import models

    path = models.cache_path()
    db = models.load(path)
    typer.echo(f"cache: {path}")
    typer.echo(f"key:   {models.cache_key()}")
    if db is None:
        typer.echo("state: not built (run `seeplan models build`)")
        return
    typer.echo(f"state: {len(db.views)} reference views, {path.stat().st_size / 1e6:.1f} MB")
    for shape in db.shapes():
        views = [v for v in db.views if v.shape == shape]
        ext = np.mean([v.described.extents for v in views], axis=0) * 1000
        typer.echo(f"  {shape:26s} {len(views):2d} views, sensed extents "
                   f"{ext[0]:.0f} x {ext[1]:.0f} x {ext[2]:.0f} mm")


def _write_pictures(solved, out: Path) -> list[Path]:
    """plan.json, perception.png, storyboard.png, final.png in ``out``."""
    from seeplan.endtoend.storyboard import final_picture, storyboard
    from seeplan.feasibility.recognition import RecognitionSource
    from seeplan.perception.overlay import draw

    out.mkdir(parents=True, exist_ok=True)
    written = [out / "plan.json", out / "perception.png"]
    (out / "plan.json").write_text(json.dumps(solved.to_json(), indent=2))
    draw(solved.planning.perception, out / "perception.png")
    plans = [jp.plan for jp in solved.result.plans if jp.feasible] or [jp.plan for jp in solved.result.plans]
    if plans:
        problem = solved.planning.problem
        seen = solved.recognised()
        storyboard(problem, plans[0], seen, out / "storyboard.png",
                   f"{problem.name} · {solved.result.strategy}: {len(plans[0])} steps, "
                   f"{len(seen)} of {len(problem.objects)} objects looked at")
        # the final render needs every shape: recognise the rest, for the picture only
        rest = RecognitionSource(solved.planning.perception, solved.db)
        shapes = {o: seen.get(o) or rest.recognise(o) for o in problem.objects}
        final_picture(problem, plans[0], shapes, out / "final.png")
        written += [out / "storyboard.png", out / "final.png"]
    return written


def _solve(scene: Path, task: Path | None, strategy: str, options: Options, as_json: bool,
           out: Path | None) -> int:
    from seeplan.endtoend.solve import StageError, solve as run_solve

    def on_query(q) -> None:
        r = q.recognition
        typer.echo(f"  query {q.object}: {r.shape} (confidence {r.confidence:.2f}) in {r.time_s:.2f} s")

    def on_perceived(sp) -> None:
        per = sp.perception
        typer.echo(f"perception: {len(per.objects)} objects in {per.time_s:.2f} s")
        for b in per.objects:
            typer.echo(f"  {b.name:5s} {b.cell:8s} {b.orientation.value}")
        typer.echo(f"planning with {strategy}; perception queries as they happen:")

    try:
        solved = run_solve(scene, task, strategy, options, _model_db,
                           None if as_json else on_query, None if as_json else on_perceived)
    except StageError as e:
        _fail(str(e))
    written: list[Path] = []
    if out is not None:
        try:
            written = _write_pictures(solved, out)
        except OSError as e:
            _fail(f"output: {out}: {e.strerror or e}")
    r = solved.result
    if as_json:
        typer.echo(json.dumps(solved.to_json(), indent=2))
    else:
        if not solved.queries:
            typer.echo("  (none)")
        for jp in r.plans:
            flag = "" if jp.feasible else "  (infeasible by the true shapes)"
            typer.echo(f"plan, {len(jp.plan)} steps{flag}:")
            typer.echo(str(jp.plan) if jp.plan.moves else "(empty plan)")
        typer.echo(_summary(solved.planning.problem, r))
        for path in written:
            typer.echo(f"wrote {path}")
    return EXIT_SOLVED if r.status is Status.SOLVED else EXIT_UNSOLVED


@app.command()
def solve(
    scene: Annotated[Path, typer.Argument(help="scene folder (color.png, depth.png, camera.json)")],
    task: Annotated[Path | None, typer.Option(help="task file (default: SCENE/task.yaml)")] = None,
    strategy: Annotated[StrategyName, typer.Option(help="how perception is integrated")] = StrategyName.int,
    plans: Annotated[int, typer.Option(min=1, help="number of feasible plans wanted")] = 1,
    timeout: Annotated[float | None, typer.Option(min=0.0, help="wall-clock limit for planning, s")] = None,
    seed: Annotated[int, typer.Option(min=0, help="solver seed")] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    out: Annotated[Path | None, typer.Option(help="write plan.json and the pictures here")] = None,
) -> None:
    """From a camera frame to a feasible plan: perceive, plan, recognise on demand."""
    options = Options(n_plans=plans, timeout=timeout, seed=seed)
    raise typer.Exit(_solve(scene, task, strategy.value, options, as_json, out))


@app.command()
def demo(
    out: Annotated[Path | None, typer.Option(help="folder for the scene and the pictures")] = None,
    strategy: Annotated[StrategyName, typer.Option(help="how perception is integrated")] = StrategyName.int,
    seed: Annotated[int, typer.Option(min=0, help="scene and solver seed")] = 0,
) -> None:
    """Render instance 1 as the Kinect sees it and solve it end to end."""
    import tempfile

    from seeplan.scenes.scene import render_to_folder

    folder = out or Path(tempfile.mkdtemp(prefix="seeplan-demo-"))
    try:
        render_to_folder(load_problem("instance1"), folder / "scene", seed=seed)
    except OSError as e:
        _fail(f"render: {folder}: {e.strerror or e}")
    typer.echo(f"rendered instance1 into {folder / 'scene'}")
    code = _solve(folder / "scene", None, strategy.value, Options(seed=seed), False, folder)
    raise typer.Exit(code)


@app.command()
def experiment(
    instances: Annotated[str | None, typer.Option(help="comma-separated instances")] = None,
    strategies: Annotated[str | None, typer.Option(help="comma-separated strategies")] = None,
    targets: Annotated[str | None, typer.Option(help="comma-separated numbers of feasible plans")] = None,
    runs: Annotated[int | None, typer.Option(help="runs per cell (seeds 0..runs-1)")] = None,
    timeout: Annotated[float | None, typer.Option(help="seconds per run")] = None,
    perception: Annotated[str, typer.Option(help="scene (rendered frames, real recognition) or oracle")] = "scene",
    query_latency: Annotated[float, typer.Option(min=0.0, help="oracle mode: seconds per query")] = 0.0,
    out: Annotated[Path | None, typer.Option(help="results folder (default results/<date-time>/)")] = None,
    scheduler: Annotated[str | None, typer.Option(help="tcp://HOST:PORT of a Dask scheduler, or local")] = None,
    workers: Annotated[int | None, typer.Option(min=1, help="local processes (default: the cores)")] = None,
    quick: Annotated[bool, typer.Option(help="2 runs, 60 s timeout, targets 1 and 10")] = False,
) -> None:
    """Reproduce the paper's Table 1 and timing figures (resumable)."""
    import time

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from seeplan.experiments.config import Settings, SettingsError, parse_list, parse_targets
    from seeplan.experiments.executors import DaskCluster, LocalPool
    from seeplan.experiments.experiment import run_experiment

    base = Settings.quick() if quick else Settings()
    try:
        settings = Settings(
            instances=parse_list(instances, "instances") if instances else base.instances,
            strategies=parse_list(strategies, "strategies") if strategies else base.strategies,
            targets=parse_targets(targets) if targets else base.targets,
            runs=runs if runs is not None else base.runs,
            timeout=timeout if timeout is not None else base.timeout,
            perception=perception,
            query_latency=query_latency,
        )
    except SettingsError as e:
        _fail(str(e))
    folder = out or Path("results") / time.strftime("%Y%m%d-%H%M%S")
    try:
        executor = DaskCluster(scheduler, workers) if scheduler else LocalPool(workers)
    except (RuntimeError, OSError, TimeoutError) as e:
        _fail(f"--scheduler {scheduler}: cannot connect ({e})")
    console = Console(stderr=True)
    typer.echo(f"experiment into {folder} on {executor.name}", err=True)
    columns = [TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("{task.fields[left]} left"), TimeRemainingColumn()]
    try:
        with Progress(*columns, console=console, transient=False) as bar:
            job = bar.add_task("starting", total=None, left="?")

            def on_result(spec, rec, done, total) -> None:
                st = rec.get("stats") or {}
                what = (f"{spec.instance} {spec.strategy} ->{spec.target} seed {spec.seed}: {rec['status']}"
                        f", {st.get('feasible_plans', '-')} feasible / {st.get('infeasible_plans', '-')} "
                        f"infeasible, {st.get('perception_queries', '-')} queries")
                bar.update(job, completed=done, total=total, left=total - done, description=what)

            run_experiment(settings, folder, executor, on_result)
    except SettingsError as e:
        _fail(str(e))
    finally:
        if hasattr(executor, "close"):
            executor.close()
    for f in ("runs.jsonl", "table1.md", "table1.csv", "fig_first.png", "fig_100.png", "summary.md"):
        typer.echo(str(folder / f))


@app.command("instances")
def instances() -> None:
    """List the packaged instances."""
    from seeplan.world.loader import packaged_instances

    for name in packaged_instances():
        typer.echo(name)


def main() -> None:  # pragma: no cover
    sys.exit(app())


if __name__ == "__main__":  # python -m seeplan.cli
    main()
