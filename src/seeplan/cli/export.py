"""`seeplan export`: the instance as PDDL, for the planners people already use."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from seeplan.cli.common import (
    CatalogueOption,
    ChecksMode,
    JsonOption,
    ReachOption,
    StabilityOption,
    _catalogue,
    _fail,
    _load,
    _output_dir,
    _reach,
    _stability,
    app,
)
from seeplan.cli.guard import emit_json


@app.command()
def export(
    instance: Annotated[str, typer.Argument(help="instance file (YAML/JSON) or packaged name")],
    out: Annotated[Path, typer.Option("--out", "-o", help="folder to write domain.pddl and problem.pddl in")],
    checks: Annotated[ChecksMode, typer.Option(
        help="all (as in `plan`): the checks decided from the instance's true shapes (PRE's view) as "
             "static facts; none: the bare domain, every move allowed")
    ] = ChecksMode.all,
    optimal: Annotated[bool, typer.Option(
        help="the form for optimal planners (what --planner fd runs): leaves out 'the goal first reached "
             "at the last step', which a shortest plan satisfies anyway, and deletes old values blindly")
    ] = False,
    catalogue: CatalogueOption = None,
    stability: StabilityOption = "physics",
    reach: ReachOption = "physics",
    as_json: JsonOption = False,
) -> None:
    """Write the instance as PDDL: DIR/domain.pddl and DIR/problem.pddl.

    The domain the ASP encodes (STRIPS, typing, negative preconditions, equality, action
    costs; the header comment says which), a move as pick/place(/release); under a measured
    reach relation (the default) one variant of each per part and orientation.

    \b
    Examples:
      seeplan export instance3 --out pddl
      seeplan export instance1 --out pddl --checks none --optimal"""
    cat = _catalogue(catalogue)
    from seeplan.feasibility.judge import (
        truth_decide,  # lazy: a command loads its machinery only when it runs
    )
    from seeplan.files import write_text_atomic
    from seeplan.planning.pddl import export as to_pddl

    inst = _load(instance, cat).under(_stability(stability, cat)).under(_reach(reach, cat))
    if checks is ChecksMode.all and inst.unknown_shapes:
        _fail(f"{instance}: --checks all needs every shape; unknown for {', '.join(inst.unknown_shapes)} "
              "(--checks none exports the bare domain)")
    _output_dir(out, "--out")
    fails = truth_decide(inst) if checks is ChecksMode.all else None
    try:
        ex = to_pddl(inst.problem, fails, first_reach=not optimal)
    except ValueError as e:  # an object named like one of the domain's names
        _fail(f"{instance}: {e}")
    out.mkdir(parents=True, exist_ok=True)
    for name, text in (("domain.pddl", ex.domain), ("problem.pddl", ex.problem)):
        try:
            write_text_atomic(out / name, text)
        except OSError as e:
            _fail(f"{out / name}: cannot write: {e.strerror or e}")
    if as_json:
        import json

        emit_json(json.dumps({"domain": str(out / "domain.pddl"), "problem": str(out / "problem.pddl"),
                               "form": "optimal" if optimal else "exact", "checks": checks.value,
                               "stability": inst.problem.stability.to_json(),
                                  "reach": inst.problem.reach.to_json()}))
        return
    typer.echo(f"wrote {out / 'domain.pddl'}, {out / 'problem.pddl'} "
               f"({'optimal' if optimal else 'exact'} form, checks {checks.value})")
