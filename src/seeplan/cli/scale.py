"""`seeplan scale`: clingo against Fast Downward and SymK as instances grow (resumable)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from seeplan.cli import common
from seeplan.cli.study import list_files, supervised
from seeplan.experiments.scale import ScaleSettings
from seeplan.world.families import FAMILIES, Variant

_D = ScaleSettings()
# a peer that runs out of time is shown as such (SymK's 100 plans of 3 objects take it 30 s, and a
# timed-out peer spends its whole timeout: 1 s keeps the smoke test short); the deep families at
# small sizes
QUICK = ScaleSettings(objects=(3,), grids=("5x3",), runs=1, timeout=1.0,
                      deep=(Variant("towers", 5, 3, 6, (3,)), Variant("rearrange", 5, 3, 6, (2,))))


def _ints(text: str) -> tuple[int, ...]:
    """``3..12`` or ``3,5,8``."""
    from seeplan.experiments.scale import ScaleError  # lazy: a command loads its machinery only when it runs

    try:
        if ".." in text:
            lo, hi = (int(x) for x in text.split(".."))
        else:
            values = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise ScaleError(f"--objects: {text!r} is not a range (3..12) or a list (3,5,8)") from None
    if ".." in text:
        if not 1 <= lo <= hi <= 60:  # checked before the range is made: 4..10^9 is refused at once
            raise ScaleError(f"--objects: {text!r}: give 1..60 objects, the smaller first")
        values = tuple(range(lo, hi + 1))
    values = tuple(dict.fromkeys(values))  # each count once
    if not values or any(not 1 <= v <= 60 for v in values):
        raise ScaleError(f"--objects: {text!r}: give 1..60 objects")
    return values


@common.app.command()
def scale(
    objects: Annotated[str | None, typer.Option(help="object counts: 4..12 or 4,6,8 (default 4,6,8,10,12,16,20; --quick 3)")] = None,
    grids: Annotated[str | None, typer.Option(help="grids ROWSxCOLS, comma-separated (default 5x3,8x6; "
                                                   "--quick 5x3)")] = None,
    runs: Annotated[int | None, typer.Option(min=1, max=100, help="instances per size, 1..100 (default 5)")] = None,
    timeout: common.TimeoutOption = None,
    planners: Annotated[str, typer.Option(help="rows to run: of clingo, clingo-bare, fd, symk, bound, anytime")] =
        ",".join(_D.planners),
    tasks: Annotated[str, typer.Option(help=f"task families, comma-separated: of {', '.join(FAMILIES)}; all; deep "
                                            "(--objects and --grids size the shallow ones)")] = "all",
    quick: Annotated[bool, typer.Option(help="a handful of instances in a few minutes: the smoke test")] = False,
    scheduler: common.SchedulerOption = None,
    workers: common.WorkersOption = 1,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="results folder")] = None,
    catalogue: common.CatalogueOption = None,
    stability: common.StabilityOption = "physics",
    reach: common.ReachOption = "physics",
    as_json: common.JsonOption = False,
) -> None:
    """The scale study: clingo against Fast Downward and SymK, shallow and deep tasks.

    Time to the first shortest plan (clingo, clingo-bare: --levers none, Fast Downward) and to
    100 plans (clingo, SymK), checks none and PRE, the queries of PRE, REPL, INT and the bound,
    and PRE and INT anytime, on seeded instances of each task family; writes scale.csv,
    scale.md, fig_scale.png, fig_queries.png, fig_hypothesis.png and fig_depth.png.

    \b
    Examples:
      seeplan scale --quick --out scale
      seeplan scale --objects 4..12 --tasks towers,two-towers --out scale"""
    cat = common._catalogue(catalogue)
    rel = common._stability(stability, cat)
    reach_rel = common._reach(reach, cat)
    from seeplan.experiments.scale import (  # lazy: a command loads its machinery only when it runs
        ROWS,
        ScaleError,
        run_study,
    )
    from seeplan.world.families import FamilyError, family_names

    if out is None:
        common._fail("--out DIR is required (the study resumes from it)")
    base = QUICK if quick else _D
    try:
        chosen = tuple(dict.fromkeys(p.strip() for p in planners.split(",") if p.strip()))
        known = {r[0] for r in ROWS}
        bad = [p for p in chosen if p not in known]
        if bad or not chosen:
            raise ScaleError(f"--planners: {', '.join(bad) or 'none given'}: choose of {', '.join(sorted(known))}")
        try:
            families = family_names(tasks)
        except FamilyError as e:
            raise ScaleError(str(e)) from None
        s = ScaleSettings(objects=_ints(objects) if objects is not None else base.objects,
                          grids=tuple(dict.fromkeys(g.strip() for g in grids.split(",") if g.strip()))
                          if grids is not None else base.grids,
                          runs=runs or base.runs, timeout=timeout or base.timeout, planners=chosen, catalogue=cat,
                          stability=rel, reach=reach_rel, tasks=families, deep=base.deep)
        if not s.grids:
            raise ScaleError(f"--grids {grids!r}: give ROWSxCOLS, comma-separated (like 5x3,8x6)")
        s.instances()  # checks the grids
    except ScaleError as e:
        common._fail(str(e))
    if any(p in ("fd", "symk") for p in s.planners):
        from seeplan.planning.peers import (  # lazy: a command loads its machinery only when it runs
            PeerUnavailable,
            require,
        )

        try:
            for p in ("fd", "symk"):
                if p in s.planners:
                    require(p)
        except PeerUnavailable as e:
            common._fail(str(e))

    def work(executor, tick):
        def on_result(rec: dict, done: int, total: int) -> None:
            tick(f"{rec['instance']} {rec['planner']} {rec['strategy']} {rec['target']}: {rec['status']}", done, total)

        return run_study(s, out, executor, on_result)

    records = supervised("scale study", out, scheduler, workers, work, (ScaleError,))
    list_files(out, ("runs.jsonl", "scale.csv", "scale.md", "fig_scale.png", "fig_queries.png", "fig_hypothesis.png",
                     "fig_depth.png"), records, as_json)
