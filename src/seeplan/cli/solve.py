"""`seeplan solve` and `seeplan demo`: from a camera frame to a plan and its pictures."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from seeplan.cli import common
from seeplan.cli.guard import armed, emit_json
from seeplan.planning.status import Status
from seeplan.strategies import Options
from seeplan.world.catalogue import Catalogue
from seeplan.world.reach import ReachRelation
from seeplan.world.stability import StabilityRelation


def _write_pictures(solved, out: Path) -> list[Path]:
    """plan.json, perception.png, storyboard.png, final.png in ``out``."""
    from seeplan.adapters.recognition import RecognitionSource
    from seeplan.endtoend.storyboard import (  # lazy: a command loads its machinery only when it runs
        final_picture,
        storyboard,
    )
    from seeplan.files import write_text_atomic
    from seeplan.perception.overlay import draw

    out.mkdir(parents=True, exist_ok=True)
    written = [out / "plan.json", out / "perception.png"]
    write_text_atomic(out / "plan.json", json.dumps(solved.to_json(), indent=2))
    draw(solved.planning.perception, out / "perception.png")
    best = solved.result.best
    plans = [best.plan] if best is not None else []
    if plans:
        problem = solved.planned
        seen = solved.recognised()
        shown = next(jp for jp in solved.result.plans if jp.plan == plans[0])
        storyboard(problem, plans[0], seen, out / "storyboard.png",
                   f"{problem.name} · {solved.result.strategy} (prior {solved.result.prior}): {len(plans[0])} steps, "
                   f"{len(seen)} of {len(problem.objects)} objects looked at"
                   + (" — infeasible by the true shapes" if shown.feasible is False else ""),
                   shown.why if shown.feasible is False else ())
        # the final render needs every shape: recognise the rest, for the picture only
        rest = RecognitionSource(solved.planning.perception, solved.db)
        shapes = {o: seen.get(o) or rest.recognise(o) for o in problem.objects}
        final_picture(problem, plans[0], shapes, out / "final.png")
        written += [out / "storyboard.png", out / "final.png"]
    return written


def _record(solved, path: Path) -> None:
    """The pass as a Rerun recording: perception, the queries, the plan to carry out."""
    from seeplan.endtoend.viewer import (  # lazy: a command loads its machinery only when it runs
        log_perception,
        log_plan,
        log_query,
        open_recording,
    )

    with open_recording(path) as rec:
        log_perception(rec, solved.planning.perception)
        for q in solved.queries:
            r = q.recognition
            log_query(rec, q.object, r.shape, r.confidence, r.orientation.value if r.orientation else None)
        best = solved.result.best
        if best is not None:
            log_plan(rec, solved.planned, best.plan, solved.planning.perception)


def _simulation(solved) -> dict | None:
    """The plan to carry out replayed in MuJoCo, with the true shapes when the scene
    has them, else the recognised ones (the others recognised for this only)."""
    from seeplan.adapters.recognition import (
        RecognitionSource,  # lazy: a command loads its machinery only when it runs
    )
    from seeplan.physics.replay import replay
    from seeplan.world.task import Instance

    best = solved.result.best
    if best is None:
        return None
    problem = solved.planned
    shapes = solved.planning.truth
    if shapes is None:
        seen, rest = solved.recognised(), RecognitionSource(solved.planning.perception, solved.db)
        shapes = {o: seen.get(o) or rest.recognise(o) for o in problem.objects}
    from seeplan.world.hand import packaged_hand

    return replay(Instance(problem, shapes), best.plan, hand=packaged_hand()).to_json()


def _write_outputs(solved, out: Path | None, rerun: Path | None) -> list[Path]:
    """The Rerun recording and the pictures, as asked; exit 2 with one line when they cannot be written."""
    written: list[Path] = []
    if rerun is not None:
        try:
            _record(solved, rerun)
            written.append(rerun)
        except (OSError, RuntimeError) as e:
            common._fail(f"{rerun}: cannot write the recording: {e}")
    if out is not None:
        try:
            written = _write_pictures(solved, out)
        except OSError as e:
            common._fail(f"output: {out}: {e.strerror or e}")
    return written


def _print_solved(solved, sim: dict | None, explanation: dict | None, written: list[Path]) -> None:
    """The text report of a solve: queries, corrections, plans, why, summary, simulation, files."""
    r = solved.result
    if not solved.queries:
        typer.echo("  (none)")
    for c in solved.corrections:
        typer.echo(f"  correction: {c.object} is {c.after}, not {c.before} (recognition); re-planned")
    for jp in r.plans:
        flag = "  (infeasible by the true shapes)" if jp.feasible is False else ""
        typer.echo(f"plan, {len(jp.plan)} steps{flag}:")
        typer.echo(str(jp.plan) if jp.plan.moves else "(empty plan)")
    for line in common._why_lines(r):  # the summary and the why on stderr, as `plan` says them
        typer.echo(line, err=True)
    if explanation is not None:
        typer.echo(explanation["text"])
    typer.echo(common._summary(solved.planning.problem, r), err=True)
    if sim is not None:
        fell = [f"{s['t']}: {', '.join(s['fell'])}" for s in sim["steps"] if s["fell"]]
        typer.echo("simulated in MuJoCo: " + ("every step as the plan predicts" if sim["matches"]
                                               else f"does NOT match (fell: {'; '.join(fell)})"))
    for path in written:
        typer.echo(f"wrote {path}")


def _solve(scene: Path, task: Path | None, strategy: str, options: Options, as_json: bool,
           out: Path | None, catalogue: Catalogue, stability: StabilityRelation, prior: str = "catalogue",
           frame: dict | None = None,
           rerun: Path | None = None, simulate: bool = False, explain: bool = False,
           reach: ReachRelation | str = "physics") -> int:
    from seeplan.api import StageError, solve_scene  # lazy: the API loads clingo and Open3D

    if out is not None:
        made = not out.exists()
        common._output_dir(out, "--out")  # before the work, so no result is lost to a bad path
    if rerun is not None:
        common._output_file(rerun, "--rerun", (".rrd",))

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
        solved = solve_scene(scene, task, strategy, options, prior=prior, catalogue=catalogue, stability=stability,
                             reach=reach, db_loader=armed(common._model_db, options.timeout, "solve", as_json),
                             on_query=None if as_json else on_query,
                             on_perceived=None if as_json else on_perceived, **(frame or {}))
    except StageError as e:
        if out is not None and made and out.is_dir() and not any(out.iterdir()):
            out.rmdir()  # a failed solve leaves no empty --out behind
        if e.timed_out:  # the run's --timeout: a timeout as plan reports one (exit 1), not bad input
            if as_json:
                emit_json(json.dumps({"status": "timeout", "error": str(e)}))
            typer.echo(f"timeout: {e}", err=True)
            return common.EXIT_UNSOLVED
        common._fail(str(e))
    written = _write_outputs(solved, out, rerun)
    r = solved.result
    sim = _simulation(solved) if simulate else None
    explanation = common._explanation(solved.planned, r) if explain else None
    if as_json:
        extra = {**({"simulation": sim} if simulate else {}),
                 **({"explanation": explanation} if explanation is not None else {})}
        emit_json(json.dumps({**solved.to_json(), **extra}, indent=2))
    else:
        _print_solved(solved, sim, explanation, written)
    return common.EXIT_SOLVED if r.status is Status.SOLVED else common.EXIT_UNSOLVED


@common.app.command()
def solve(
    scene: Annotated[Path, typer.Argument(help="scene folder (color.png, depth.png, camera.json), or a ROS "
                                               "bag (.bag, or a ROS 2 folder) with --camera")],
    task: Annotated[Path | None, typer.Option(help="task file (default: SCENE/task.yaml)")] = None,
    topic: Annotated[str | None, typer.Option(help="bag: the PointCloud2 or depth Image topic")] = None,
    index: Annotated[int | None, typer.Option(min=0, max=10**9, help="bag: which message of the topic (default 0)")] = None,
    camera: Annotated[Path | None, typer.Option(help="bag: camera.json with table_from_camera and grid")] = None,
    strategy: Annotated[common.StrategyName, typer.Option(help="how perception is integrated")] = common.StrategyName.int,
    plans: Annotated[int, typer.Option(min=1, max=10**7, help="number of feasible plans wanted, 1..10^7")] = 1,
    timeout: common.TimeoutOption = None,
    seed: common.SeedOption = 0,
    prior: Annotated[common.PriorName, typer.Option(help=common.PRIOR_HELP)] = common.PriorName.catalogue,
    as_json: common.JsonOption = False,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="write plan.json and the pictures here")] = None,
    rerun: Annotated[Path | None, typer.Option(help="log the pass for the Rerun viewer to this .rrd file")] = None,
    simulate: Annotated[bool, typer.Option(help="replay the plan found in MuJoCo (seeplan simulate)")] = False,
    rejected: Annotated[int, typer.Option(min=0, max=10**6, help=common.REJECTED_HELP)] = 20,
    explain: Annotated[bool, typer.Option(help=common.EXPLAIN_HELP)] = False,
    recognizer: Annotated[str | None, typer.Option(
        help="package.module:callable answering (cluster, candidates) -> (shape, confidence), used "
             "instead of the built-in recognition")] = None,
    recognizer_timeout: Annotated[float, typer.Option(min=0.01, max=1e5,
                                                      help="seconds a recognizer may take per answer")] = 10.0,
    catalogue: common.CatalogueOption = None,
    stability: common.StabilityOption = "physics",
    reach: common.ReachOption = "physics",
    levers: common.LeversOption = common.LeversName.default,
    anytime: common.AnytimeOption = False,
) -> None:
    """From a camera frame to a feasible plan: perceive, plan, recognise on demand.

    SCENE is a scene folder (`seeplan render`), a recorded cloud (.pcd/.ply), or a ROS bag.

    \b
    Examples:
      seeplan render instance1 --out scene1 && seeplan solve scene1
      seeplan solve scene1 --out result --json
      seeplan solve robot.bag --task task.yaml --topic /camera/depth/points"""
    cat = common._catalogue(catalogue)
    rel = common._stability(stability, cat)
    reach_rel = common._reach(reach, cat)
    common._check_anytime(anytime, strategy.value, plans)
    options = Options(n_plans=plans, timeout=timeout, seed=seed, rejected=rejected,
                      levers=levers is common.LeversName.default, anytime=anytime)
    if scene.is_dir() and (scene / "color.png").exists():  # a scene folder carries its own camera
        given = [f for f, v in (("--camera", camera), ("--topic", topic), ("--index", index)) if v is not None]
        if given:
            common._fail(f"{given[0]} applies to a bag or a recorded cloud; {scene} is a scene folder with its "
                         "own camera.json")
    frame = {"topic": topic, "index": index, "camera": camera}
    if recognizer is not None:
        from seeplan.adapters.plugin import (  # lazy: a command loads its machinery only when it runs
            PluginError,
            load_recognizer,
        )

        try:
            frame["recognizer"] = load_recognizer(recognizer)  # type: ignore[assignment]
            frame["recognizer_timeout"] = recognizer_timeout  # type: ignore[assignment]
        except PluginError as e:
            common._fail(str(e))
    raise typer.Exit(_solve(scene, task, strategy.value, options, as_json, out, cat, rel, prior.value, frame, rerun,
                            simulate, explain, reach_rel))


@common.app.command()
def demo(
    out: Annotated[Path | None, typer.Option("--out", "-o", help="folder for the scene and the pictures")] = None,
    strategy: Annotated[common.StrategyName, typer.Option(help="how perception is integrated")] = common.StrategyName.int,
    seed: common.SeedOption = 0,
    catalogue: common.CatalogueOption = None,
    stability: common.StabilityOption = "physics",
    reach: common.ReachOption = "physics",
    as_json: common.JsonOption = False,
) -> None:
    """Try it: render instance 1 as the Kinect sees it and solve it end to end.

    Writes the scene, plan.json, perception.png, storyboard.png and final.png into
    --out (default: a new folder it prints).

    \b
    Examples:
      seeplan demo
      seeplan demo --out demo/"""
    cat = common._catalogue(catalogue)
    rel = common._stability(stability, cat)
    reach_rel = common._reach(reach, cat)
    import tempfile  # lazy: a command loads its machinery only when it runs

    from seeplan.scenes.scene import render_to_folder

    folder = out or Path(tempfile.mkdtemp(prefix="seeplan-demo-"))
    inst = common._load("instance1", cat)
    try:
        render_to_folder(inst, folder / "scene", seed=seed)
    except OSError as e:
        common._fail(f"render: {folder}: {e.strerror or e}")
    typer.echo(f"rendered instance1 into {folder / 'scene'}", err=as_json)
    code = _solve(folder / "scene", None, strategy.value, Options(seed=seed), as_json, folder, cat, rel,
                  reach=reach_rel)
    raise typer.Exit(code)
