"""`seeplan physics table` and `seeplan simulate`: the stability rule and plans in MuJoCo."""

from __future__ import annotations

import json
from dataclasses import asdict, replace
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from seeplan.cli import layout
from seeplan.cli.common import (
    EXIT_SOLVED,
    EXIT_UNSOLVED,
    PLACEMENT_HELP,
    CatalogueOption,
    JsonOption,
    SeedOption,
    StabilityOption,
    WorkersOption,
    _catalogue,
    _fail,
    _load,
    _output_dir,
    _placement_error,
    _reach,
    _stability,
    app,
)
from seeplan.cli.guard import emit_json
from seeplan.cli.scenes import _plan_from_json
from seeplan.files import TooLarge, load_json, read_bounded
from seeplan.world.loader import packaged_instances

physics_app = typer.Typer(cls=layout.Group, no_args_is_help=True, help="The stability rule against MuJoCo.")
app.add_typer(physics_app, name="physics")

TABLE_HELP = """Measure the stability relation: which (shape, orientation) stands on which.

For every pair of (upper shape, orientation) on (lower shape, orientation) of the catalogue
(24 x 24 = 576 pairs for the packaged one), place the upper as the planner would (centred on the
lower, contact face down, released 0.5 mm above it) in --trials placements with seeded
placement error (--placement-error), simulate 2 s (1 ms steps, friction 0.5); physics calls
the pair stable when in at least 95 % of the trials the upper ends within 5 mm and 10 degrees of
its placed pose and still rests on the lower. These parameters are fixed, never tuned to the
rule.  Cached by the parameters and the catalogue (the packaged one's ships).

\b
Examples:
  seeplan physics table --quick
  seeplan physics table --catalogue my_objects.yaml --out physics"""


def _physics():
    try:
        import mujoco  # noqa: F401
    except ImportError:
        _fail("physics needs MuJoCo: pip install 'seeplan[physics]'")


@physics_app.command("table", help=TABLE_HELP)
def table(
    as_json: JsonOption = False,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="write physics.png and summary.txt here")] = None,
    force: Annotated[bool, typer.Option(help="recompute even when cached")] = False,
    quick: Annotated[bool, typer.Option(help="one pair per (shape, orientation) as the upper (24 for the "
                                             "packaged catalogue), not cached: a smoke test")] = False,
    placement_error: Annotated[str, typer.Option(help=PLACEMENT_HELP)] = "5,5",
    trials: Annotated[int, typer.Option(min=1, max=1000, help="placements per pair, 1..1000")] = 20,
    workers: WorkersOption = None,
    catalogue: CatalogueOption = None,
) -> None:
    cat = _catalogue(catalogue)
    mm, deg = _placement_error(placement_error)
    import time  # lazy: a command loads its machinery only when it runs

    from rich.progress import Progress

    from seeplan.files import write_text_atomic

    _physics()
    from seeplan.physics import report  # lazy: a command loads its machinery only when it runs
    from seeplan.physics import table as tbl

    params = replace(tbl.PARAMETERS, offset_mm=mm, yaw_deg=deg, trials=trials)
    if out is not None:
        _output_dir(out, "--out")
    start = time.perf_counter()
    n = len(tbl.items(cat)) if quick else len(tbl.pairs(cat))
    with Progress(console=Console(stderr=True), transient=True) as bar:
        job = bar.add_task(f"physics: {n} pairs × {trials} trials", total=n)
        tick = lambda k, _: bar.update(job, completed=k)  # noqa: E731
        if quick:
            results, cached = tbl.compute(cat, tick, workers, subset=tbl.quick_pairs(cat), p=params), False
        else:
            results, cached = tbl.table(cat, progress=tick, use_cache=not force, p=params, workers=workers)
    elapsed = time.perf_counter() - start
    agree = sum(r.agrees for r in results)
    if out is not None:
        report.matrix_png(results, out / "physics.png", cat)
        write_text_atomic(out / "summary.txt", report.summary(results, cat) + "\n")
        if not quick:  # a relation needs every pair
            write_text_atomic(out / "relation.json", json.dumps(tbl.relation_json(results, cat, params), indent=0))
    if as_json:
        emit_json(json.dumps({"pairs": [asdict(r) for r in results], "agreement": round(agree / len(results), 4),
                               "parameters": asdict(params), "cached": cached,
                               "time_s": round(elapsed, 2)}, indent=2))
        return
    typer.echo(report.summary(results, cat))
    typer.echo(f"{'from the cache' if cached else 'computed'} in {elapsed:.1f} s"
               + (f"; wrote {out / 'physics.png'}, {out / 'summary.txt'}"
                  + ("" if quick else f", {out / 'relation.json'}") if out else ""), err=True)


TOWERS_HELP = """Measure what each stack carries: the load relation over towers.

For every stack the measured pair relation lets stand (an object, lying as it lies, on another or on
the table: 411 for the packaged catalogue), and for each load k = 1..4: --trials seeded towers of
k more objects on it, each drawn among those the relation allows there (standing on the one below,
carrying the ones above it by the earlier loads' results), every placement with the stability
table's error (5 mm, 5 degrees), settled 1 s.  A tower counts against the stack when the lowest
part that moved is the stack's own or the one placed on it.  A stack carries k when 95 % of its
towers did not count against it; its capacity is the largest such k (4: any load).  Shapes that
differ only in colour are measured once.  Writes relation.json (the pair relation with its loads)
and towers.txt to --out; the packaged catalogue's relation ships with its loads, so plans under
--stability physics judge whole towers (about 25 minutes on 2 cores).

\b
Examples:
  seeplan physics towers --quick
  seeplan physics towers --out physics"""


@physics_app.command("towers", help=TOWERS_HELP)
def towers(
    out: Annotated[Path | None, typer.Option("--out", "-o", help="write relation.json and towers.txt here")] = None,
    quick: Annotated[bool, typer.Option(help="the 24 stacks on the table, load 1, one trial each, "
                                             "no relation written: a smoke test")] = False,
    trials: Annotated[int, typer.Option(min=1, max=1000, help="towers per stack and load, 1..1000")] = 20,
    workers: WorkersOption = None,
    catalogue: CatalogueOption = None,
) -> None:
    cat = _catalogue(catalogue)
    _physics()
    import time  # lazy: a command loads its machinery only when it runs

    from rich.progress import Progress

    from seeplan.files import write_text_atomic
    from seeplan.physics import towers as tw

    relation = _stability("physics", cat)
    if out is not None:
        _output_dir(out, "--out")
    wanted = [s for s in tw.stacks(relation, cat) if s[2] is None] if quick else None
    start = time.perf_counter()
    with Progress(console=Console(stderr=True), transient=True) as bar:
        job = bar.add_task("towers: stacks × loads", total=None)
        results = tw.compute_loads(relation, cat, 1 if quick else trials,
                                   lambda k, n: bar.update(job, completed=k, total=n), workers,
                                   subset=wanted, max_load=1 if quick else tw.MAX_LOAD)
    text = tw.summary(results)
    typer.echo(text)
    if out is not None:
        write_text_atomic(out / "towers.txt", text + "\n")
        if not quick:
            data = tw.relation_with_loads(cat, results, trials)
            write_text_atomic(out / "relation.json", json.dumps(data, indent=0))
    typer.echo(f"measured in {time.perf_counter() - start:.1f} s"
               + (f"; wrote {out / 'towers.txt'}" + ("" if quick else f", {out / 'relation.json'}") if out else ""),
               err=True)


REACH_HELP = """Measure the reach relation: which neighbour blocks the hand's reach to which part.

For every (neighbour shape, orientation) x (target shape, orientation) of the catalogue (24 x 24 for
the packaged one) and every neighbouring cell that could matter (front, front_left, front_right,
left, right, in the approach frame, each for the axial and the diagonal approach), --trials seeded placements of both parts (5 mm, 5 degrees
about their cells' centres), settled; then the hand (the packaged youBot-sized gripper; `seeplan
catalogue show` prints it and its grasps) reaches the target along its path (down a 30 degree line
from the robot's side, the last 30 mm straight down), closes, and leaves the way it came with the
part.  A trial touches when the hand or the part comes into contact with the neighbour; a reach is clear when at least 95 % of its trials touched nothing.  Each reach is measured with the
neighbour on the table and raised to each level (on a lying part, a standing one, two lying, higher:
on a pedestal, to a height drawn over the level's range in each trial).  Shapes that differ only in
colour are measured once, and a neighbour lying more than 20 mm beside all the hand sweeps is
recorded clear without a trial (about half the reaches), as is a trial whose neighbour is clear of
every box the hand passes through.  Writes reach.json, reach.png (the table), reach-levels.png and
summary.txt to --out (the packaged catalogue's relation ships: about 13 minutes on 2 cores).

\b
Examples:
  seeplan physics reach --quick
  seeplan physics reach --out reach"""


@physics_app.command("reach", help=REACH_HELP)
def reach(
    out: Annotated[Path | None, typer.Option("--out", "-o", help="write reach.json, reach.png, "
                                                                 "reach-levels.png and summary.txt here")] = None,
    quick: Annotated[bool, typer.Option(help="one target per (shape, orientation) as the neighbour in front, "
                                             "one trial each, no relation written: a smoke test")] = False,
    trials: Annotated[int, typer.Option(min=1, max=1000, help="placements per reach, 1..1000")] = 10,
    workers: WorkersOption = None,
    catalogue: CatalogueOption = None,
) -> None:
    cat = _catalogue(catalogue)
    _physics()
    import time  # lazy: a command loads its machinery only when it runs

    from rich.progress import Progress

    from seeplan.files import write_text_atomic
    from seeplan.physics import reach as rc
    from seeplan.physics import reach_report
    from seeplan.world.hand import packaged_hand

    if out is not None:
        _output_dir(out, "--out")
    params = replace(rc.PARAMETERS, trials=1 if quick else trials)
    hand = packaged_hand()
    start = time.perf_counter()
    with Progress(console=Console(stderr=True), transient=True) as bar:
        job = bar.add_task(f"reach: {params.trials} trials per reach", total=None)
        results = rc.compute(cat, hand, params, lambda k, n: bar.update(job, completed=k, total=n), workers,
                             subset=rc.quick_configurations(cat) if quick else None)
    text = reach_report.summary(results, params.min_share)
    typer.echo(text)
    if out is not None:
        write_text_atomic(out / "summary.txt", text + "\n")
        reach_report.matrix_png(results, out / "reach.png", cat, params.min_share)
        reach_report.levels_png(results, out / "reach-levels.png", params.min_share)
        if not quick:  # a relation needs every reach
            rc.save(results, cat, out / "reach.json", hand, params)
    typer.echo(f"measured in {time.perf_counter() - start:.1f} s"
               + (f"; wrote {out / 'summary.txt'}, {out / 'reach.png'}" + ("" if quick else f", {out / 'reach.json'}")
                  if out else ""), err=True)


PLAN_LIMIT = 64 * 2**20  # a plan file of 100 000 plans is about 30 MB


def _plan_file(path: Path) -> tuple[dict, int]:
    try:
        data = load_json(read_bounded(path, PLAN_LIMIT))
    except TooLarge as e:
        _fail(str(e))
    except OSError as e:
        _fail(f"{path}: cannot read: {e.strerror or e}")
    except ValueError:
        _fail(f"{path}: not JSON (give the output of `seeplan plan --json` or solve's plan.json)")
    if not isinstance(data, dict) or not isinstance(data.get("plans"), list):
        _fail(f"{path}: plans: missing (give the output of `seeplan plan --json` or solve's plan.json)")
    return data, len(data["plans"])


def simulate_plan(inst, plan, as_json: bool, out: Path | None, error: tuple[float, float] = (0.0, 0.0),
                  seed: int = 0) -> int:
    """Replay ``plan`` on ``inst`` (placements within ``error``); print; the exit code."""
    from seeplan.physics.replay import replay  # lazy: a command loads its machinery only when it runs
    from seeplan.world.hand import packaged_hand

    r = replay(inst, plan, error, seed, hand=packaged_hand())
    if out is not None:
        from seeplan.physics.report import frames_png  # lazy: a command loads its machinery only when it runs

        try:
            frames_png(inst, r, out)
        except OSError as e:
            _fail(f"{out}: cannot write the frames: {e.strerror or e}")
    if as_json:
        emit_json(json.dumps({**r.to_json(), "stability": inst.problem.stability.to_json(),
                               "placement_error": list(error), "seed": seed, "hand": packaged_hand().name},
                              indent=2))
    else:
        for s in r.steps:
            state = "settled" if s.settled else "still moving"
            fell = f"; fell or misplaced: {', '.join(s.fell)}" if s.fell else ""
            hit = "".join(f"; the hand touched {c.touched} while {c.phase}ing (it moved {c.moved_mm:.0f} mm)"
                          for c in s.collisions)
            typer.echo(f"{s.t}: {s.move}  {state}, moved up to {s.max_displacement_mm:.1f} mm{fell}{hit}")
        typer.echo("matches the plan's states" if r.matches else "does NOT match the plan's states")
    return EXIT_SOLVED if r.matches else EXIT_UNSOLVED


@app.command()
def simulate(
    plan: Annotated[Path, typer.Argument(help="a `seeplan plan --json` output or solve's plan.json")],
    instance: Annotated[str | None, typer.Option(help="instance file or packaged name (default: the plan's)")] = None,
    plan_index: Annotated[int, typer.Option(min=0, help="which plan of the file")] = 0,
    as_json: JsonOption = False,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="write one frame per step and strip.png here")] = None,
    catalogue: CatalogueOption = None,
    stability: StabilityOption = "physics",
    placement_error: Annotated[str | None, typer.Option(
        help=PLACEMENT_HELP + " (default: the relation's, 5,5 for the rule)")] = None,
    seed: SeedOption = 0,
) -> None:
    """Replay a plan in MuJoCo and compare each step with the state it predicts.

    Each moved object is lifted and placed at its destination pose (within the placement
    error), left to settle 1 s, and every object's cell, orientation and height is compared
    with the plan's state.  Exit 0 when every step matches, 1 when one does not, 2 on bad input
    (a plan made under another stability relation included).

    \b
    Examples:
      seeplan plan instance3 --json > plan.json && seeplan simulate plan.json
      seeplan simulate plan.json --out frames --placement-error 5,5"""
    cat = _catalogue(catalogue)
    rel = _stability(stability, cat)
    error = _placement_error(placement_error) if placement_error is not None else (
        float(rel.parameters.get("offset_mm", 5.0)), float(rel.parameters.get("yaw_deg", 5.0)))
    _physics()
    from seeplan.planning.validate import (
        validate_plan,  # lazy: a command loads its machinery only when it runs
    )

    if out is not None:
        _output_dir(out, "--out")
    data, n = _plan_file(plan)
    if plan_index >= n:
        _fail(f"{plan}: plans.{plan_index}: the file has {n} plan(s)")
    named = data.get("instance")
    if instance is None and named is not None and str(named) not in packaged_instances():
        _fail(f"{plan}: instance: {named!r} is not a packaged instance; give --instance FILE "
              "(a path written inside a plan file is never followed)")
    name = instance or named
    if not name:
        _fail(f"{plan}: instance: missing; give --instance")
    inst = _load(str(name), cat).under(rel)
    if named is not None and inst.name != named:
        _fail(f"{plan}: instance: the plan is for {named}, not {inst.name}")
    if inst.unknown_shapes:
        _fail(f"{name}: shapes unknown for {', '.join(inst.unknown_shapes)}: the simulation needs them")
    moves = _plan_from_json(plan, plan_index)
    verdict = validate_plan(inst.problem, moves)
    if not verdict:
        _fail(f"{plan}: plans.{plan_index} does not run on {inst.name}: {verdict}")
    made = data.get("stability") or {"name": "rule"}  # files before relations were planned by the rule
    if not isinstance(made, dict) or not isinstance(made.get("name"), str):
        _fail(f"{plan}: stability: {made!r} is not the relation a plan file records (name and hash)")
    if made.get("hash") != rel.to_json().get("hash"):  # the rule has none; a table is its content
        _fail(f"{plan}: stability: the plan was made under {made.get('name')} {made.get('hash', '')}".rstrip()
              + f", not {rel.label()}: replay it with --stability {made.get('name')} (or plan again)")
    raise typer.Exit(simulate_plan(inst, moves, as_json, out, error, seed))


@physics_app.command("study")
def study(
    out: Annotated[Path, typer.Option("--out", "-o", help="write study.json, study.md and fig_replay.png here")],
    quick: Annotated[bool, typer.Option(help="11 instances instead of 323: the smoke test")] = False,
    placement_error: Annotated[str, typer.Option(help=PLACEMENT_HELP)] = "5,5",
    side: Annotated[str, typer.Option(
        "--side", help="both; stability (study.md, .json, fig_replay.png); or reach: the measured reach "
                       "against the rule, plans carried out by the hand on the shallow and deep families "
                       "(reach_study.md, .json, fig_reach.png)")] = "both",
    workers: WorkersOption = None,
    catalogue: CatalogueOption = None,
) -> None:
    """Shortest plans under the rule and under the relation, replayed in MuJoCo.

    The stability side: the paper's instances, random ones and towers of three or four, planned
    under the rule and under the measured relation and replayed with the placement error; what
    the rule costs; INT's queries.  The reach side: the reach relation
    against the rule over every pair it measured, and on the paper's instances and the task
    families the shortest plans under each and the blind plans it rejects, carried out by the hand.

    \b
    Examples:
      seeplan physics study --quick --out physics"""
    if side not in ("both", "stability", "reach"):
        _fail(f"--side {side!r}: choose both, stability or reach")
    cat = _catalogue(catalogue)
    error = _placement_error(placement_error)
    _physics()
    from rich.progress import Progress  # lazy: a command loads its machinery only when it runs

    from seeplan.experiments.physics_study import StudySettings, run_study, summary
    from seeplan.world.stability import RULE

    _output_dir(out, "--out")
    settings = replace(StudySettings.quick() if quick else StudySettings(), error=error)
    relations = [RULE, _stability("physics", cat)]
    names = []
    if side != "reach":
        with Progress(console=Console(stderr=True), transient=True) as bar:
            job = bar.add_task("plan and replay under each relation", total=None)
            records = run_study(settings, relations, out, workers,
                                lambda k, n: bar.update(job, completed=k, total=n))
        f = summary(records, [r.name for r in relations])
        for n in ("rule", "physics"):
            x = f[n]
            typer.echo(f"{n}: {x['replayed']} of {x['plans']} plans replay as predicted ({x['share']:.1%}); "
                       f"towers {x['towers_replayed']} of {x['towers']}; INT queries {x['int_queries_mean']:.2f}")
        names += ["study.md", "study.json", "fig_replay.png"]
    if side != "stability":
        from seeplan.experiments.reach_study import ReachSettings, run_reach_study

        sets = replace(ReachSettings.quick() if quick else ReachSettings(), error=error)
        with Progress(console=Console(stderr=True), transient=True) as bar:
            job = bar.add_task("plan and carry out with the hand", total=None)
            f = run_reach_study(sets, _reach("physics", cat), cat, relations[1], out, workers,
                                lambda k, n: bar.update(job, completed=k, total=n))
        for key, what in (("physics_clean", "shortest plans under physics touch nothing"),
                          ("rule_clean", "shortest plans under the rule touch nothing"),
                          ("blind_collide", "blind plans rejected for reach really collide")):
            yes, of = f["all"][key]
            typer.echo(f"reach: {what}: {yes} of {of}")
        names += ["reach_study.md", "reach_study.json", "fig_reach.png"]
    for name in names:
        typer.echo(str(out / name))
