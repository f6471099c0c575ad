"""`seeplan experiment`: the paper's evaluation."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from seeplan.cli.common import _executor, CatalogueOption, _catalogue, _stability, PRIOR_HELP, PriorName, _fail, _output_dir, app
from seeplan.experiments.config import Settings
from seeplan.strategies import STRATEGIES
from seeplan.world.loader import packaged_instances


_D = Settings()
_Q = Settings.quick()


def _csv(xs) -> str:
    return ",".join(map(str, xs))


@app.command()
def experiment(
    instances: Annotated[str | None, typer.Option(
        help=f"comma-separated instances, of: {_csv(packaged_instances())} (default: {_csv(_D.instances)})")] = None,
    strategies: Annotated[str | None, typer.Option(
        help=f"comma-separated strategies, of: {_csv(STRATEGIES)} (default: {_csv(_D.strategies)})")] = None,
    targets: Annotated[str | None, typer.Option(
        help=f"comma-separated numbers of feasible plans (default: {_csv(_D.targets)}; "
             f"--quick {_csv(_Q.targets)})")] = None,
    runs: Annotated[int | None, typer.Option(
        help=f"runs per cell, seeds 0..runs-1 (default: {_D.runs}; --quick {_Q.runs})")] = None,
    timeout: Annotated[float | None, typer.Option(
        help=f"seconds per run (default: {_D.timeout:g}; --quick {_Q.timeout:g})")] = None,
    perception: Annotated[str, typer.Option(
        help="scene | oracle. scene: rendered frames, bottom-up perception, real recognition; oracle: the "
             "true shapes with --query-latency")] = "scene",
    query_latency: Annotated[float, typer.Option(min=0.0, max=3600.0, help="oracle mode only: seconds per query, 0..3600")] = 0.0,
    prior: Annotated[PriorName, typer.Option(help=PRIOR_HELP)] = PriorName.catalogue,
    out: Annotated[Path | None, typer.Option(help="results folder (default: results/<date-time>/)")] = None,
    scheduler: Annotated[str | None, typer.Option(help="tcp://HOST:PORT of a Dask scheduler, or local "
                                                       "(default: a local process pool)")] = None,
    workers: Annotated[int | None, typer.Option(min=1, max=256, help="local processes, 1..256 (default: the cores)")] = None,
    quick: Annotated[bool, typer.Option(
        help=f"{_Q.runs} runs, {_Q.timeout:g} s timeout, targets {_csv(_Q.targets)}")] = False,
    catalogue: CatalogueOption = None,
    stability: Annotated[str, typer.Option(help="what decides a stack check: rule (the paper's, the default "
                                                "here), physics, or a relation.json FILE")] = "rule",
    as_json: Annotated[bool, typer.Option("--json", help="print a summary object at the end")] = False,
) -> None:
    """Reproduce the paper's Table 1 and timing figures (resumable)."""
    cat = _catalogue(catalogue)
    rel = _stability(stability, cat)
    import time  # lazy: a command loads its machinery only when it runs

    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    from seeplan.experiments.config import SettingsError, parse_list, parse_targets  # lazy: a command loads its machinery only when it runs
    from seeplan.experiments.experiment import run_experiment

    base = Settings.quick() if quick else Settings()
    try:
        settings = Settings(
            instances=parse_list(instances, "instances") if instances is not None else base.instances,
            strategies=parse_list(strategies, "strategies") if strategies is not None else base.strategies,
            targets=parse_targets(targets) if targets is not None else base.targets,
            runs=runs if runs is not None else base.runs,
            timeout=timeout if timeout is not None else base.timeout,
            perception=perception,
            query_latency=query_latency,
            prior=prior.value,
            catalogue=cat,
            stability=rel,
        )
    except SettingsError as e:
        _fail(str(e))
    folder = out or Path("results") / time.strftime("%Y%m%d-%H%M%S")
    executor = _executor(scheduler, workers)  # a bad scheduler leaves no empty --out behind
    _output_dir(folder, "--out")  # before any work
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

            records = run_experiment(settings, folder, executor, on_result)
    except SettingsError as e:
        _fail(str(e))
    finally:
        if hasattr(executor, "close"):
            executor.close()
    files = [str(folder / f) for f in ("runs.jsonl", "table1.md", "table1.csv", "fig_first.png", "fig_100.png",
                                       "summary.md")]
    if as_json:
        import json

        typer.echo(json.dumps({"out": str(folder), "runs": len(records) if records is not None else None,
                               "files": files}))
        return
    for f in files:
        typer.echo(f)
