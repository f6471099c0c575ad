"""`seeplan experiment`: the paper's evaluation."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from seeplan.cli import common
from seeplan.cli.study import list_files, supervised
from seeplan.experiments.config import Settings
from seeplan.strategies import STRATEGIES
from seeplan.world.loader import packaged_instances

_D = Settings()
_Q = Settings.quick()


def _csv(xs) -> str:
    return ",".join(map(str, xs))


@common.app.command()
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
    timeout: common.TimeoutOption = None,
    perception: Annotated[str, typer.Option(
        help="scene | oracle. scene: rendered frames, bottom-up perception, real recognition; oracle: the "
             "true shapes with --query-latency")] = "scene",
    query_latency: Annotated[float, typer.Option(min=0.0, max=3600.0, help="oracle mode only: seconds per query, 0..3600")] = 0.0,
    prior: Annotated[common.PriorName, typer.Option(help=common.PRIOR_HELP)] = common.PriorName.catalogue,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="results folder (default: results/<date-time>/)")] = None,
    scheduler: common.SchedulerOption = None,
    workers: common.WorkersOption = None,
    quick: Annotated[bool, typer.Option(
        help=f"{_Q.runs} runs, {_Q.timeout:g} s timeout, targets {_csv(_Q.targets)}")] = False,
    catalogue: common.CatalogueOption = None,
    stability: Annotated[str, typer.Option(help="what decides a stack check: rule (the paper's, the default "
                                                "here), physics, or a relation.json FILE")] = "rule",
    reach: Annotated[str, typer.Option(help="what decides a reach check: rule (the paper's 60 mm, the default "
                                            "here), physics, or a reach.json FILE")] = "rule",
    as_json: common.JsonOption = False,
) -> None:
    """Reproduce the paper's Table 1 and timing figures (resumable).

    Stability defaults to the paper's rule here (every other command: physics), because this
    command reproduces the paper.  An interrupted run resumes from --out.

    \b
    Examples:
      seeplan experiment --quick --out results/quick
      seeplan experiment --out results/full"""
    cat = common._catalogue(catalogue)
    rel = common._stability(stability, cat)
    reach_rel = common._reach(reach, cat)
    import time  # lazy: a command loads its machinery only when it runs

    from seeplan.experiments.config import (  # lazy: a command loads its machinery only when it runs
        SettingsError,
        parse_list,
        parse_targets,
    )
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
            reach=reach_rel,
        )
    except SettingsError as e:
        common._fail(str(e))
    folder = out or Path("results") / time.strftime("%Y%m%d-%H%M%S")

    def work(executor, tick):
        def on_result(spec, rec, done, total) -> None:
            st = rec.get("stats") or {}
            tick(f"{spec.instance} {spec.strategy} ->{spec.target} seed {spec.seed}: {rec['status']}"
                 f", {st.get('feasible_plans', '-')} feasible / {st.get('infeasible_plans', '-')} "
                 f"infeasible, {st.get('perception_queries', '-')} queries", done, total)

        return run_experiment(settings, folder, executor, on_result)

    title = ("experiment under the paper's stability rule (it reproduces the paper; --stability physics for the "
             "measured relation)" if stability == "rule" else f"experiment under --stability {stability}")
    records = supervised(title, folder, scheduler, workers, work, (SettingsError,))
    list_files(folder, ("runs.jsonl", "table1.md", "table1.csv", "fig_first.png", "fig_100.png", "summary.md"),
               records, as_json)
