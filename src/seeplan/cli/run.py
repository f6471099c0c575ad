"""`seeplan run`: the robot's loop in MuJoCo, one episode or the study."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from seeplan.cli import common
from seeplan.cli.guard import emit_json, hard_timeout
from seeplan.cli.study import supervised

FAULTS_HELP = ("comma list of recognition=P (a wrong shape with probability P), placement=MM[,DEG] (each "
               "placement within ±MM, ±DEG), knock=K (K times, a part moved or tipped over), drop=P (a grasp "
               "fails with probability P); or none")
QUICK_EPISODES = 2
QUICK_LEVELS = ("none", "recognition=0.2,placement=8,knock=2,drop=0.1")
QUICK_TASKS = ("shallow", "towers")
MAX_EPISODES = 100_000  # per fault level and relation: 2 x 100 000 episodes would take weeks already


@common.app.command()
def run(
    instance: Annotated[str | None, typer.Argument(help="a packaged instance name or an instance file "
                                                        "(omit with --episodes for the study)")] = None,
    strategy: Annotated[common.StrategyName, typer.Option(help="how perception is integrated")] = common.StrategyName.int,
    prior: Annotated[common.PriorName, typer.Option(help=common.PRIOR_HELP)] = common.PriorName.catalogue,
    stability: common.StabilityOption = "physics",
    reach: common.ReachOption = "physics",
    recognizer: Annotated[str | None, typer.Option(
        help="package.module:callable answering (cluster, candidates) -> (shape, confidence)")] = None,
    recognizer_timeout: Annotated[float, typer.Option(min=0.01, max=1e5,
                                                      help="seconds a recognizer may take per answer")] = 10.0,
    catalogue: common.CatalogueOption = None,
    faults: Annotated[str, typer.Option(help=FAULTS_HELP)] = "none",
    seed: common.SeedOption = 0,
    max_replans: Annotated[int, typer.Option(min=0, max=1000, help="replans before the episode fails")] = 10,
    open_loop: Annotated[bool, typer.Option("--open-loop", help="plan once, act blind: the baseline")] = False,
    timeout: common.TimeoutOption = 300.0,
    as_json: common.JsonOption = False,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="episode: episode.json and storyboard.png; study: the "
                                                  "results folder (resumable)")] = None,
    rerun: Annotated[Path | None, typer.Option(help="log every look for the Rerun viewer to this .rrd file")] = None,
    episodes: Annotated[int | None, typer.Option(help="the study: episodes per fault level and relation")] = None,
    fault_levels: Annotated[str | None, typer.Option(
        help="the study's fault levels, ';'-separated (default: none, and two)")] = None,
    relations: Annotated[str | None, typer.Option(
        help="the study's relations, comma-separated (default physics,rule; --quick: physics)")] = None,
    tasks: Annotated[str | None, typer.Option(help=(
        "the study's families in turn: shallow, towers, two-towers, crowded, rearrange; all; deep "
        "(default all)"))] = None,
    quick: Annotated[bool, typer.Option("--quick", help=f"the study's smoke test: {QUICK_EPISODES} episodes, two "
                                                         f"levels, {','.join(QUICK_TASKS)}")] = False,
    scheduler: common.SchedulerOption = None,
    workers: common.WorkersOption = None,
    anytime: common.AnytimeOption = False,
    plan_timeout: Annotated[float | None, typer.Option(min=0.01, max=1e6, help=(
        "seconds each planning call may take (default: the episode's time left; with --anytime 5, and "
        "the shortest plan found by then is carried out)"))] = None,
) -> None:
    """The robot's loop in MuJoCo: look, plan, recognise, move, look again, replan.

    Each look renders a Kinect frame and perceives it; the loop replans whenever the world is not
    as predicted.  Exit 0 when the goal holds (seen and true), 1 on failure (with why), 2 on bad
    input.  With --episodes (or --quick): the study of task success under faults, closed loop
    against open loop.

    \b
    Examples:
      seeplan run instance3
      seeplan run instance3 --faults recognition=0.05,placement=5,knock=1 --seed 2 --out ep
      seeplan run --quick --out loop"""
    cat = common._catalogue(catalogue)
    if episodes is not None or quick:
        if instance is not None:
            common._fail("give an INSTANCE for one episode, or --episodes/--quick for the study, not both")
        episode_only = [flag for flag, given in (
            ("--anytime", anytime), ("--plan-timeout", plan_timeout is not None), ("--faults", faults != "none"),
            ("--recognizer", recognizer is not None), ("--rerun", rerun is not None), ("--seed", seed != 0),
            ("--max-replans", max_replans != 10), ("--open-loop", open_loop),
            ("--prior", prior is not common.PriorName.catalogue), ("--stability", stability != "physics"))
            if given]
        if episode_only:
            common._fail(f"{episode_only[0]} applies to one episode (run INSTANCE), not to the study "
                         "(it takes --fault-levels and --relations)")
        raise typer.Exit(_study(episodes, quick, fault_levels, relations, tasks, strategy.value, cat, timeout, out,
                                common._reach(reach, cat),
                                scheduler, workers, as_json))
    study_only = [flag for flag, given in (("--fault-levels", fault_levels), ("--relations", relations),
                                           ("--tasks", tasks), ("--scheduler", scheduler), ("--workers", workers))
                  if given is not None]
    if study_only:
        common._fail(f"{study_only[0]} applies to the study (--episodes N or --quick), not to one episode")
    if instance is None:
        common._fail("give an INSTANCE (a packaged name or a file), or --episodes N --out DIR for the study")
    common._check_anytime(anytime, strategy.value)
    from seeplan.endtoend.faults import FaultError, parse_faults  # lazy: loaded when it runs

    try:
        spec = parse_faults(faults)
    except FaultError as e:
        common._fail(str(e))
    inst = common._load(instance, cat)
    if inst.unknown_shapes:
        common._fail(f"{inst.name}: the simulated world needs every true shape; unknown: {', '.join(inst.unknown_shapes)}")
    rel = common._stability(stability, inst.catalogue)
    reach_rel = common._reach(reach, inst.catalogue)
    if out is not None:
        common._output_dir(out, "--out")
    if rerun is not None:
        common._output_file(rerun, "--rerun", (".rrd",))
    plugin = None
    if recognizer is not None:
        from seeplan.adapters.plugin import PluginError, load_recognizer  # lazy: loaded when it runs

        try:
            plugin = load_recognizer(recognizer)
        except PluginError as e:
            common._fail(str(e))
    hard_timeout(timeout, "run", as_json)
    raise typer.Exit(_episode(inst, strategy.value, prior.value, rel, spec, seed, max_replans, not open_loop,
                              timeout, plugin, recognizer_timeout, as_json, out, rerun, anytime, plan_timeout,
                              reach_rel))


def _episode(inst, strategy, prior, rel, spec, seed, max_replans, closed, timeout, plugin, recognizer_timeout,
             as_json, out, rerun, anytime=False, plan_timeout=None, reach="physics") -> int:
    from contextlib import ExitStack

    from seeplan.adapters.plugin import PluginError
    from seeplan.api import run as run_episode  # lazy: the API loads clingo, Open3D and MuJoCo
    from seeplan.endtoend.record import step_account

    stack = ExitStack()  # the recording: renamed into place when the episode ends, removed if it is cut short
    rec = None
    if rerun is not None:
        from seeplan.endtoend.viewer import (  # lazy: rerun-sdk is the optional viewer extra
            log_perception,
            open_recording,
        )

        try:
            rec = stack.enter_context(open_recording(rerun))
        except (OSError, RuntimeError) as e:
            common._fail(f"{rerun}: cannot write the recording: {e}")

    def on_look(k: int, p) -> None:
        if rec is not None:
            rec.set_time("look", sequence=k)
            log_perception(rec, p)

    def on_step(st) -> None:
        if as_json:
            return
        if st.move is None:
            typer.echo(f"look 1: {common._count(st.look['objects'], 'object')}; "
                       f"{common._count(st.queries, 'query', 'queries')}; plan: "
                       f"{', '.join(st.plan) if st.plan else 'none'}")
            return
        typer.echo(f"  {st.move}: {step_account(st)}")

    with stack:
        try:
            ep = run_episode(inst, strategy, prior=prior, stability=rel, reach=reach, faults=spec, seed=seed,
                             max_replans=max_replans, closed=closed, timeout=timeout, recognizer=plugin,
                             recognizer_timeout=recognizer_timeout, db_loader=common._model_db, on_step=on_step,
                             on_look=on_look, anytime=anytime, plan_timeout=plan_timeout)
        except PluginError as e:
            common._fail(str(e))
    data = ep.to_json()
    if out is not None:
        from seeplan.endtoend.episode_board import episode_board  # lazy: matplotlib
        from seeplan.files import write_text_atomic

        try:
            out.mkdir(parents=True, exist_ok=True)
            write_text_atomic(out / "episode.json", json.dumps(data, indent=2))
            episode_board(ep, out / "storyboard.png")
        except OSError as e:
            common._fail(f"{out}: cannot write the episode: {e.strerror or e}")
    if as_json:
        emit_json(json.dumps(data, indent=2))
    else:
        verdict = "success" if ep.success else "failure"
        typer.echo(f"{verdict}: {ep.reason} — {common._count(ep.moves, 'move')}, {common._count(ep.replans, 'replan')}, "
                   f"{common._count(ep.queries, 'query', 'queries')}, {common._count(ep.looks, 'look')}, "
                   f"{sum(ep.times.values()):.1f} s")
        if out is not None:
            typer.echo(f"wrote {out / 'episode.json'} and {out / 'storyboard.png'}")
    return 0 if ep.success else 1


def _study(episodes, quick, fault_levels, relations, tasks, strategy, cat, timeout, out, reach, scheduler, workers,
           as_json) -> int:
    from seeplan.endtoend.faults import FaultError, parse_faults
    from seeplan.experiments.loop_report import cells, family_cells
    from seeplan.experiments.loop_study import LEVELS, LoopStudyError, LoopStudySettings, run_study

    if out is None:
        common._fail("--out DIR is required for the study (it resumes from it)")
    if episodes is not None and not 1 <= episodes <= MAX_EPISODES:
        common._fail(f"--episodes {episodes}: give 1..{MAX_EPISODES}")
    levels = tuple(x.strip() for x in fault_levels.split(";") if x.strip()) if fault_levels is not None else (
        QUICK_LEVELS if quick else LEVELS)
    if not levels:
        common._fail(f"--fault-levels {fault_levels!r}: give at least one level (none, or a --faults list)")
    try:
        by_label = {parse_faults(lv).label(): lv for lv in levels}  # each level once
    except FaultError as e:
        common._fail(str(e))
    levels = tuple(by_label.values())
    names = [r.strip() for r in (relations if relations is not None else ("physics" if quick else "physics,rule"))
             .split(",") if r.strip()]
    if not names:
        common._fail(f"--relations {relations!r}: give at least one of physics, rule, FILE")
    rels = tuple({r.label(): r for r in (common._stability(n, cat) for n in names)}.values())  # each once
    from seeplan.world.families import FamilyError, family_names

    try:
        families = family_names(tasks) if tasks is not None else (QUICK_TASKS if quick else family_names("all"))
    except FamilyError as e:
        common._fail(str(e))
    s = LoopStudySettings(episodes=episodes or QUICK_EPISODES, levels=levels, relations=rels, strategy=strategy,
                          timeout=min(timeout, 120.0), catalogue=cat, tasks=families, reach=reach)

    def work(executor, tick):
        return run_study(s, out, executor, lambda rec, done, total: tick("episodes", done, total))

    records = supervised("loop study", out, scheduler, workers, work, (LoopStudyError,)) or []
    table = {f"{f} | {rel} | {loop}": {k: v for k, v in x.items()} for (f, rel, loop), x in cells(records).items()}
    if as_json:
        per_family = {f"{f} | {rel} | {loop} | {fam}": x for (f, rel, loop, fam), x in family_cells(records).items()}
        emit_json(json.dumps({"out": str(out), "episodes": len(records), "tasks": list(families), "cells": table,
                              "families": per_family}, indent=2))
    else:
        typer.echo((out / "summary.md").read_text())
        typer.echo(f"wrote {out / 'runs.csv'}, {out / 'summary.md'} and {out / 'fig_success.png'}")
    return 0
