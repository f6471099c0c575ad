"""`seeplan render`, `perceive`, `recognize` and `models`: scenes, perception, recognition."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from seeplan.cli import layout
from seeplan.cli.common import (
    CatalogueOption,
    JsonOption,
    SeedOption,
    _catalogue,
    _fail,
    _load,
    _model_db,
    _output_dir,
    _output_file,
    app,
)
from seeplan.cli.guard import emit_json
from seeplan.files import TooLarge, load_json, read_bounded
from seeplan.world.loader import InstanceError
from seeplan.world.shapes import Orientation
from seeplan.world.task import Move, Plan


def _plan_instance(path: Path) -> str | None:
    """The instance a plan file names, if it names one."""
    try:
        data = load_json(read_bounded(path, 64 * 2**20))
    except (OSError, ValueError, UnicodeDecodeError):  # TooLarge included
        return None
    name = data.get("instance") if isinstance(data, dict) else None
    return name if isinstance(name, str) else None


def _plan_from_json(path: Path, index: int) -> Plan:
    """Plan ``index`` of a ``seeplan plan --json`` output file."""
    try:
        data = load_json(read_bounded(path, 64 * 2**20))
        entry = data["plans"][index]
        steps = entry["steps"]
        for k, step in enumerate(steps):
            bad = [f for f in ("object", "to", "orientation") if not isinstance(step.get(f), str)]
            if bad:
                _fail(f"{path}: plans.{index}.steps.{k}.{bad[0]}: {step.get(bad[0])!r} is not a name")
        moves = tuple(Move(s["object"], s["to"], Orientation(s["orientation"])) for s in steps)
        bad_t = [k for k, s in enumerate(steps) if "t" in s and s["t"] != k]
        if bad_t:
            _fail(f"{path}: plans.{index}.steps.{bad_t[0]}.t: {steps[bad_t[0]]['t']!r}, but it is step {bad_t[0]}")
        if "length" in entry and entry["length"] != len(steps):
            _fail(f"{path}: plans.{index}.length: {entry['length']!r}, but the plan has {len(steps)} steps")
    except TooLarge as e:
        _fail(str(e))
    except OSError as e:
        _fail(f"{path}: cannot read: {e.strerror}")
    except (ValueError, KeyError, IndexError, TypeError, AttributeError) as e:
        _fail(f"{path}: plans.{index}: not a plan of `seeplan plan --json` output ({e})")
    return Plan(moves)


@app.command()
def render(
    instance: Annotated[str, typer.Argument(help="instance file (YAML/JSON) or packaged name")],
    out: Annotated[Path, typer.Option("--out", "-o", help="scene folder to write")],
    seed: SeedOption = 0,
    ideal: Annotated[bool, typer.Option(help="switch every sensor effect off")] = False,
    after: Annotated[
        Path | None, typer.Option(help="render the state after a plan (a `seeplan plan --json` file)")
    ] = None,
    plan_index: Annotated[int, typer.Option(min=0, help="which plan of --after")] = 0,
    catalogue: CatalogueOption = None,
) -> None:
    """Render INSTANCE as the robot's Kinect sees it into a scene folder.

    \b
    Examples:
      seeplan render instance1 --out scene1
      seeplan render instance3 --out after --after plan.json"""
    cat = _catalogue(catalogue)
    from seeplan.planning.validate import (  # lazy: a command loads its machinery only when it runs
        final_state,
        validate_plan,
    )
    from seeplan.scenes.scene import render_to_folder

    inst = _load(instance, cat)
    if inst.unknown_shapes:
        _fail(f"{instance}: shapes unknown for {', '.join(inst.unknown_shapes)}: a scene is rendered from "
              "every object's shape")
    problem = inst.problem
    state, label = None, "initial state"
    if after is not None:
        named = _plan_instance(after)
        if named is not None and named != problem.name:
            _fail(f"{after}: instance: the plan is for {named}, not {problem.name}")
        plan_ = _plan_from_json(after, plan_index)
        verdict = validate_plan(problem, plan_)
        if not verdict:
            _fail(f"{after}: plans.{plan_index} does not run on {problem.name}: {verdict}")
        state, label = final_state(problem, plan_), f"after plan {plan_index} of {after.name}"
    _output_dir(out, "--out")
    try:
        elapsed = render_to_folder(inst, out, state=state, seed=seed, ideal=ideal, label=label)
    except OSError as e:
        _fail(f"--out {out}: cannot write the scene folder ({e.strerror or e}); nothing was left half-written")
    typer.echo(str(out))
    typer.echo(f"rendered {problem.name} ({label}, seed {seed}) in {elapsed:.2f} s", err=True)


def _write_perception(result, image: Path | None, rerun: Path | None) -> None:
    """The overlay picture and the Rerun log, as asked; exit 2 with one line when they cannot be written."""
    if image is not None:
        from seeplan.perception.overlay import draw  # lazy: a command loads its machinery only when it runs

        try:
            draw(result, image)
        except OSError as e:
            _fail(f"{image}: cannot write the image: {e.strerror}")
    if rerun is not None:
        from seeplan.endtoend.viewer import (  # lazy: a command loads its machinery only when it runs
            log_perception,
            open_recording,
        )

        try:
            with open_recording(rerun) as rec:
                log_perception(rec, result)
        except (OSError, RuntimeError) as e:
            _fail(f"{rerun}: cannot write the recording: {e}")


@app.command()
def perceive(
    scene: Annotated[Path, typer.Argument(help="scene folder, a .pcd/.ply point cloud, or a ROS bag "
                                               "(.bag, or a ROS 2 folder with metadata.yaml)")],
    task: Annotated[Path | None, typer.Option(help="task file naming the task objects "
                                                   "(default: SCENE/task.yaml when there is one)")] = None,
    topic: Annotated[str | None, typer.Option(help="bag: the PointCloud2 or depth Image topic "
                                                   "(default: its only PointCloud2 topic)")] = None,
    index: Annotated[int | None, typer.Option(min=0, max=10**9, help="bag: which message of the topic (default 0)")] = None,
    camera: Annotated[Path | None, typer.Option(help="bag or cloud: camera.json with table_from_camera "
                                                     "and grid, to place objects on the grid")] = None,
    as_json: JsonOption = False,
    image: Annotated[Path | None, typer.Option(help="write an overlay PNG here")] = None,
    rerun: Annotated[Path | None, typer.Option(help="log the pass for the Rerun viewer to this .rrd file")] = None,
    as_instance: Annotated[
        bool, typer.Option("--as-instance", help="print the perceived initial state as an instance file")
    ] = False,
    catalogue: CatalogueOption = None,
) -> None:
    """Bottom-up perception: find, place and name the objects of one frame.

    \b
    Examples:
      seeplan perceive scene1 --image overlay.png
      seeplan perceive scene1 --as-instance > perceived.yaml"""
    cat = _catalogue(catalogue)
    from seeplan.api import bottom_up, read_frame  # lazy: a command loads its machinery only when it runs
    from seeplan.perception.associate import load_task
    from seeplan.perception.io import PerceptionError
    from seeplan.perception.perceive import to_problem

    if task is None and scene.is_dir() and (scene / "task.yaml").is_file():
        task = scene / "task.yaml"  # as recognize, plan and solve do
    if image is not None:
        _output_file(image, "--image", (".png", ".jpg", ".jpeg"))
    if rerun is not None:
        _output_file(rerun, "--rerun", (".rrd",))
    try:
        spec = load_task(task) if task is not None else None
        result = bottom_up(read_frame(scene, topic=topic, index=index, camera=camera), spec)
        problem = None
        if as_instance:
            if spec is None:
                _fail("--as-instance needs --task (the goal and the task objects)")
            problem = to_problem(result, spec, str(scene), cat)
    except (PerceptionError, InstanceError) as e:
        _fail(str(e))
    _write_perception(result, image, rerun)
    if problem is not None:
        import yaml  # lazy: a command loads its machinery only when it runs

        from seeplan.world.loader import instance_to_dict
        from seeplan.world.task import Instance

        as_dict = instance_to_dict(Instance(problem, {}))
        if as_json:  # the instance as one JSON object (an instance file may be JSON)
            emit_json(json.dumps(as_dict, indent=2))
        else:
            typer.echo(yaml.safe_dump(as_dict, sort_keys=False).rstrip())
    elif as_json:
        emit_json(json.dumps(result.to_json(), indent=2))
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
    as_json: JsonOption = False,
    catalogue: CatalogueOption = None,
) -> None:
    """Top-down recognition: the shape of each perceived object (or of one).

    \b
    Examples:
      seeplan recognize scene1
      seeplan recognize scene1 --object obj1 --json"""
    cat = _catalogue(catalogue)
    import time  # lazy: a command loads its machinery only when it runs

    from seeplan.adapters.recognition import RecognitionSource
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
    source = RecognitionSource(result, _model_db(cat))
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
        emit_json(json.dumps({"objects": rows, "time_s": round(total, 4)}, indent=2))
    else:
        typer.echo(f"{len(rows)} objects recognised in {total:.2f} s", err=True)


models_app = typer.Typer(cls=layout.Group, help="The recognition model database.", no_args_is_help=True)
app.add_typer(models_app, name="models")


@models_app.command("build")
def models_build(
    force: Annotated[bool, typer.Option(help="rebuild even when the cache is valid")] = False,
    catalogue: CatalogueOption = None,
    as_json: JsonOption = False,
) -> None:
    """Build (or rebuild) the cached model database.

    \b
    Examples:
      seeplan models build
      seeplan models build --catalogue my_objects.yaml"""
    cat = _catalogue(catalogue)
    from seeplan.cache import CacheUnwritable, writable_cache_dir
    from seeplan.perception import models  # lazy: a command loads its machinery only when it runs

    try:
        writable_cache_dir()  # the command's one job is to fill the cache: a folder it cannot write is bad input
    except CacheUnwritable as e:
        _fail(str(e))

    if force:
        models.cache_path(cat).unlink(missing_ok=True)
    db = _model_db(cat)
    if as_json:
        emit_json(json.dumps({"views": len(db.views), "shapes": list(db.shapes()),
                               "path": str(db.path) if db.path else None}))
        return
    typer.echo(f"{len(db.views)} reference views of {len(db.shapes())} shapes: {db.path or '(not cached)'}")


@models_app.command("info")
def models_info(catalogue: CatalogueOption = None,
                as_json: JsonOption = False) -> None:
    """Where the database is cached, its key, and what it holds.

    \b
    Examples:
      seeplan models info --json"""
    cat = _catalogue(catalogue)
    from seeplan.perception import models  # lazy: a command loads its machinery only when it runs

    path = models.cache_path(cat)
    db = models.load(path, cat)
    info: dict = {"cache": str(path), "key": models.cache_key(cat), "built": db is not None}
    if db is not None:
        info["views"] = len(db.views)
        info["megabytes"] = round(path.stat().st_size / 1e6, 2)
        info["shapes"] = {}
        for shape in db.shapes():
            views = [v for v in db.views if v.shape == shape]
            ext = np.mean([v.described.extents for v in views], axis=0) * 1000
            info["shapes"][shape] = {"views": len(views), "sensed_extents_mm": [round(float(x), 1) for x in ext]}
    if as_json:
        emit_json(json.dumps(info, indent=2))
        return
    typer.echo(f"cache: {path}")
    typer.echo(f"key:   {info['key']}")
    if db is None:
        typer.echo("state: not built (run `seeplan models build`)")
        return
    typer.echo(f"state: {info['views']} reference views, {info['megabytes']:.1f} MB")
    for shape, x in info["shapes"].items():
        e = x["sensed_extents_mm"]
        typer.echo(f"  {shape:26s} {x['views']:2d} views, sensed extents {e[0]:.0f} x {e[1]:.0f} x {e[2]:.0f} mm")
