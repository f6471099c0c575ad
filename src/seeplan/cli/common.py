"""Shared pieces of the command line: the app, exit codes, errors, summaries."""

from __future__ import annotations

import os
from enum import Enum
from pathlib import Path
from typing import Annotated, NoReturn

import typer
from rich.console import Console

from seeplan.cli import layout
from seeplan.strategies import StrategyResult
from seeplan.wording import counted as _count
from seeplan.world.catalogue import Catalogue, CatalogueError
from seeplan.world.loader import InstanceError, load_instance
from seeplan.world.task import Instance, Problem

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="seeplan: look only where the plan needs it.",
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain helps: one line per option where it fits, no boxes
    cls=layout.Group,
    context_settings=layout.CONTEXT,
)

EXIT_SOLVED, EXIT_UNSOLVED, EXIT_BAD_INPUT = 0, 1, 2


class ChecksMode(str, Enum):
    all = "all"
    none = "none"


def _fail(message: str) -> NoReturn:
    typer.echo(f"seeplan: {message}", err=True)
    raise typer.Exit(EXIT_BAD_INPUT)


def _output_dir(path: Path, what: str) -> None:
    """Exit 2 now, before the work, unless ``path`` can be an output folder."""
    from seeplan.files import (  # lazy: a command loads its machinery only when it runs
        OutputError,
        check_output_dir,
    )

    try:
        check_output_dir(path, what)
    except OutputError as e:
        _fail(str(e))


def _output_file(path: Path, what: str, suffixes: tuple[str, ...] = ()) -> None:
    """Exit 2 now, before the work, unless ``path`` can be written as such a file."""
    from seeplan.files import (  # lazy: a command loads its machinery only when it runs
        OutputError,
        check_output_file,
    )

    try:
        check_output_file(path, what, suffixes)
    except OutputError as e:
        _fail(str(e))


def _load(instance: str, catalogue: Catalogue | None = None) -> Instance:
    try:
        return load_instance(instance, catalogue)
    except InstanceError as e:
        _fail(str(e))


def _json_mode(value: bool) -> bool:
    """``--json`` given: stdout is the JSON's alone (:func:`seeplan.cli.guard.json_stdout`)."""
    if value:
        from seeplan.cli.guard import json_stdout

        json_stdout()
    return value


JsonOption = Annotated[bool, typer.Option("--json", callback=_json_mode, is_eager=True,
                                          help="print one JSON object (a study: its summary, at the end)")]
SeedOption = Annotated[int, typer.Option(
    min=0, max=2**31 - 1, help="the solver's, and of what is generated or simulated (placements, faults, noise)")]
TimeoutOption = Annotated[float | None, typer.Option(
    min=0.0, max=1e6, help="seconds: of planning (plan, solve, bound; exit 1 past it), of the episode (run), of each "
                           "run (studies)")]
SchedulerOption = Annotated[str | None, typer.Option(
    help="tcp://HOST:PORT of a Dask scheduler, or local (default: a local process pool)")]
WorkersOption = Annotated[int | None, typer.Option(
    min=1, max=256, help="local processes (default: the cores; scale: 1, timings undisturbed)")]


class LeversName(str, Enum):
    default = "default"
    none = "none"


LeversOption = Annotated[LeversName, typer.Option(
    help="clingo's search control: default (lower bound on the length, heuristics, symmetry breaking, "
         "pruning; same shortest plans) or none (the bare encoding, for comparison)")]


AnytimeOption = Annotated[bool, typer.Option(
    help="a feasible plan fast, then shorter ones until the shortest is proven or time is up; prints "
         "each plan, the proven lower bound and the gap (none, pre and int; one plan)")]


def _check_anytime(anytime: bool, strategy: str, plans: int = 1, planner: str = "clingo") -> None:
    """Exit 2 with one line for --anytime with what it does not support."""
    from seeplan.strategies.base import ANYTIME  # lazy: a command loads its machinery only when it runs

    if not anytime:
        return
    if strategy not in ANYTIME:
        _fail(f"--anytime: --strategy {strategy} has no anytime mode (choose of {', '.join(ANYTIME)})")
    if plans != 1:
        _fail("--anytime returns one plan at a time, each shorter than the last: it takes --plans 1")
    if planner != "clingo":
        _fail(f"--anytime runs on clingo: not with --planner {planner}")


class PriorName(str, Enum):
    none = "none"
    catalogue = "catalogue"
    extents = "extents"


PRIOR_HELP = ("shapes an unrecognised object may have: none (the paper: a check needs every shape it "
              "names), catalogue (any), extents (scenes: those that fit the measured size)")


class StrategyName(str, Enum):
    none = "none"
    pre = "pre"
    filt = "filt"
    repl = "repl"
    int = "int"


def _summary(problem: Problem, r: StrategyResult) -> str:
    t = r.stats_dict()["time_s"]
    return (
        f"{problem.name} · {r.strategy} (prior {r.prior}): {r.status.value}; {r.feasible_plans} feasible / "
        f"{r.infeasible_plans} infeasible plans; {_count(r.perception_queries, 'perception query', 'perception queries')}; "
        f"{_count(r.solver_calls, 'solver call')}; {t['total']:.3f} s "
        f"(planning {t['planning']:.3f} s, perception {t['perception']:.3f} s)" + _anytime_text(r)
    )


def _anytime_text(r: StrategyResult) -> str:
    """An anytime run's plans, lower bound and gap, for the summary line."""
    a = r.anytime
    if a is None:
        return ""
    if not a.found:
        return f"; anytime: no plan, lower bound {a.lower_bound}"
    lengths = " → ".join(str(len(f.plan)) for f in a.found)
    end = "shortest proven" if a.optimal else f"gap {a.gap}, not proven"
    return (f"; anytime: {len(a.found)} plan(s) of {lengths} steps, the first after {a.found[0].time_s:.3f} s; "
            f"lower bound {a.lower_bound} ({end})")


def _explanation(problem: Problem, r: StrategyResult) -> dict | None:
    """Why there is no plan (``--explain``), as the API says it."""
    from seeplan.api import explain_result  # lazy: a command loads its machinery only when it runs

    return explain_result(problem, r)


def _why_lines(r: StrategyResult) -> list[str]:
    """The first reason under each infeasible plan, and the rejected ones counted."""
    lines = [f"plan {i + 1} is infeasible: step {jp.why[0]['step']}: {jp.why[0]['reason']}"
             for i, jp in enumerate(r.plans) if jp.feasible is False and jp.why]
    if r.rejected_plans:
        first = r.rejected[0].why[0] if r.rejected and r.rejected[0].why else None
        lines.append(f"rejected {_count(r.rejected_plans, 'plan')}" + (
            f"; the first at step {first['step']}: {first['reason']}" if first else ""))
    return lines


REJECTED_HELP = "filt, repl, none: rejected plans listed in --json, with why (default 20)"
EXPLAIN_HELP = "when there is no plan, say why: a minimal set of goals, checks and the step bound"


def _model_db(catalogue: Catalogue):
    """The catalogue's model database; builds it with a progress bar when not cached."""
    from rich.progress import Progress  # lazy: a command loads its machinery only when it runs

    from seeplan.perception import models

    db = models.load(models.cache_path(catalogue), catalogue)
    if db is not None:
        return db
    with _transient_bar(Progress) as bar:
        job = bar.add_task("building the model database (once)", total=1)

        def tick(i: int, n: int, what: str) -> None:
            bar.update(job, completed=i, total=n, description=f"model database: {what}")

        db = models.get(catalogue, progress=tick)
    if db.path is None:  # built, but the cache folder would not take it: say so, once per run
        typer.echo(f"seeplan: warning: the cache folder {models.cache_path(catalogue).parent} is not writable, "
                   "so the model database is rebuilt on every run; set SEEPLAN_CACHE_DIR to a writable folder",
                   err=True)
    return db


CatalogueOption = Annotated[Path | None, typer.Option(
    "--catalogue", help="the shape catalogue (YAML; default: the packaged RoboCup@Work one)",
    show_default=False)]


def _catalogue(path: Path | None) -> Catalogue:
    """The catalogue of ``--catalogue``, else of ``$SEEPLAN_CATALOGUE``, else
    the packaged one; read when the command starts (exit 2 with one line when
    it is bad).  It travels with the command's problems: nothing is process-wide."""
    from seeplan.api import load_catalogue  # lazy: a command loads its machinery only when it runs
    from seeplan.world.catalogue import ENV, packaged_catalogue

    what = "--catalogue"
    if path is None and os.environ.get(ENV):
        path, what = Path(os.environ[ENV]), f"${ENV}"
    if path is None:
        return packaged_catalogue()
    try:
        return load_catalogue(path)
    except CatalogueError as e:
        _fail(f"{what}: {e}")


def _executor(scheduler: str | None, workers: int | None):
    """A Dask cluster (``--scheduler``) or a local process pool; exit 2 with one line when it cannot connect."""
    from seeplan.experiments.executors import (  # lazy: a command loads its machinery only when it runs
        DaskCluster,
        LocalPool,
    )

    if scheduler is not None and not scheduler.strip():
        _fail("--scheduler '': give tcp://HOST:PORT, or local")
    try:
        return DaskCluster(scheduler, workers) if scheduler else LocalPool(workers)
    except Exception as e:  # a bad address (bogus, foo://bar) is one line, whatever dask raises
        _fail(f"--scheduler {scheduler}: cannot connect ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})")


PLACEMENT_HELP = ("MM,DEG: a lift-and-place lands within ±MM of the support's centre (per axis) and ±DEG of "
                  "the yaw, uniformly, seeded")
CELL_MM = 120.0  # the packaged grid's pitch: a placement error beyond a cell is not an error but a miss


def _placement_error(text: str) -> tuple[float, float]:
    """``MM,DEG`` (exit 2 with one line unless both are finite, ≥ 0, and MM is within a cell)."""
    import math

    parts = text.split(",")
    try:
        mm, deg = (float(x) for x in parts) if len(parts) == 2 else (math.nan, math.nan)
    except ValueError:
        mm = deg = math.nan
    if not (math.isfinite(mm) and math.isfinite(deg)):
        _fail(f"--placement-error {text!r}: expected MM,DEG, two finite numbers (like 5,5)")
    if mm < 0 or deg < 0:
        _fail(f"--placement-error {text!r}: the error is a size, never negative")
    if mm > CELL_MM or deg > 180:
        _fail(f"--placement-error {text!r}: at most {CELL_MM:g} mm (a cell) and 180°")
    return mm, deg


StabilityOption = Annotated[str, typer.Option(
    "--stability", help="what decides a stack check: rule (the paper's), physics (measured in MuJoCo; "
                        "cached), or FILE (a `seeplan physics table` relation.json)")]


def _stability(text: str, catalogue: Catalogue):
    """The relation of ``--stability`` for ``catalogue`` (exit 2 with one line when it cannot be had)."""
    from seeplan.api import StabilityUnavailable, stability_relation  # lazy: the API loads clingo and Open3D
    from seeplan.world.stability import RelationError

    try:
        return stability_relation(text, catalogue, progress=_relation_progress())
    except (RelationError, StabilityUnavailable) as e:
        _fail(f"--stability {text}: {e}")


ReachOption = Annotated[str, typer.Option(
    "--reach", help="what decides a reach check: physics (the hand in MuJoCo, `physics reach`), rule "
                    "(the paper's 60 mm), or FILE (a reach.json)")]


def _reach(text: str, catalogue: Catalogue):
    """The reach relation of ``--reach`` for ``catalogue`` (exit 2 with one line when it cannot be had)."""
    from seeplan.api import StabilityUnavailable, reach_relation  # lazy: the API loads clingo and Open3D
    from seeplan.world.reach import ReachError

    try:
        return reach_relation(text, catalogue, progress=_relation_progress("the reach relation"))
    except (ReachError, StabilityUnavailable) as e:
        _fail(f"--reach {text}: {e}")


def _transient_bar(progress_cls):
    """A bar on stderr that leaves nothing behind: drawn on a terminal only (elsewhere, a log or a
    test's captured output, even a transient bar leaves a blank line)."""
    err = Console(stderr=True)
    return progress_cls(console=err, transient=True, disable=not err.is_terminal)


def _relation_progress(what: str = "the stability relation"):
    """A progress bar for measuring a relation (only shown when one is measured)."""
    from rich.progress import Progress

    state: dict = {}

    def tick(done: int, total: int) -> None:
        if "bar" not in state:
            state["bar"] = _transient_bar(Progress)
            state["bar"].start()
            state["job"] = state["bar"].add_task(f"measuring {what} in MuJoCo (once)", total=total)
        state["bar"].update(state["job"], completed=done)
        if done >= total:
            state["bar"].stop()

    return tick
