"""`seeplan bound`: the least possible perception queries, in hindsight."""

from __future__ import annotations

import json
from enum import Enum
from typing import Annotated

import typer

from seeplan.cli.common import (
    EXIT_UNSOLVED,
    CatalogueOption,
    JsonOption,
    ReachOption,
    StabilityOption,
    TimeoutOption,
    _catalogue,
    _fail,
    _load,
    _reach,
    _stability,
    app,
)
from seeplan.cli.guard import emit_json, hard_timeout


class BoundPrior(str, Enum):
    none = "none"
    catalogue = "catalogue"


class BoundMethod(str, Enum):
    hitting = "hitting"
    subsets = "subsets"


MAX_SUBSET_OBJECTS = 8  # 2^8 subsets; beyond that the subset form is not meant to run


@app.command()
def bound(
    instance: Annotated[str, typer.Argument(help="instance file (YAML/JSON) or packaged name")],
    prior: Annotated[BoundPrior, typer.Option(help="none (the paper: a check needs every shape it "
                                                   "names) or catalogue (any catalogue shape)")
                     ] = BoundPrior.catalogue,
    as_json: JsonOption = False,
    catalogue: CatalogueOption = None,
    stability: StabilityOption = "physics",
    reach: ReachOption = "physics",
    timeout: TimeoutOption = None,
    method: Annotated[BoundMethod, typer.Option(help="hitting (a hitting set solved as one clingo optimisation, "
                                                     "any number of objects) or subsets (by increasing size, "
                                                     f"up to {MAX_SUBSET_OBJECTS} objects); both exact")
                      ] = BoundMethod.hitting,
) -> None:
    """The least queries: the fewest objects whose shapes decide a shortest plan.

    A hindsight bound: the fewest objects whose shapes prove a shortest feasible plan feasible
    and refute every shorter plan, under the prior's decisions.  It knows the answers before
    asking, so an online strategy cannot always reach it; INT never asks fewer.  Exact: by
    default one clingo optimisation, with every shorter plan cut until none survives;
    --method subsets tries subsets by size instead.

    \b
    Examples:
      seeplan bound instance3
      seeplan bound instance3 --prior none --json"""
    hard_timeout(timeout, "bound", as_json)
    cat = _catalogue(catalogue)
    from seeplan.feasibility.priors import (
        simple_prior,  # lazy: a command loads its machinery only when it runs
    )
    from seeplan.planning.bound import BoundTimeout, least_queries
    from seeplan.planning.hitting import least_queries_hitting

    inst = _load(instance, cat).under(_stability(stability, cat)).under(_reach(reach, cat))
    if inst.unknown_shapes:
        _fail(f"{instance}: shapes unknown for {', '.join(inst.unknown_shapes)}: the bound needs the truth")
    n = len(inst.problem.objects)
    if method is BoundMethod.subsets and n > MAX_SUBSET_OBJECTS:
        _fail(f"{instance}: {n} objects; --method subsets is for at most {MAX_SUBSET_OBJECTS} (use --method hitting)")
    form = least_queries_hitting if method is BoundMethod.hitting else least_queries
    try:
        b = form(inst, simple_prior(prior.value), timeout)
    except BoundTimeout as e:
        if as_json:  # a timeout object, as plan prints one
            emit_json(json.dumps({"instance": inst.name, "prior": prior.value, "status": "timeout", "bound": None,
                                  "error": str(e), "stability": inst.problem.stability.to_json(),
                                  "reach": inst.problem.reach.to_json()}))
        typer.echo(f"seeplan: {e}", err=True)
        raise typer.Exit(EXIT_UNSOLVED) from None
    if as_json:
        emit_json(json.dumps({**b.to_json(), "stability": inst.problem.stability.to_json(),
                                  "reach": inst.problem.reach.to_json()}, indent=2))
        return
    shortest = "no feasible plan within max_steps" if b.shortest is None else f"shortest plan {b.shortest} steps"
    cert = ", ".join(b.certificate) or "nothing"
    typer.echo(f"{b.instance} (prior {b.prior}): bound {b.bound} ({cert}); {shortest}; {b.time_s:.2f} s")
