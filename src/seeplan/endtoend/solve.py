"""The system the paper describes: bottom-up perception gives the initial
state, the strategy plans, asking for recognition only when it must."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from seeplan.adapters.plugin import PluginError, PluginSource
from seeplan.adapters.priors import scene_prior
from seeplan.adapters.recognition import RecognitionSource
from seeplan.endtoend.compose import Correction, plan_with
from seeplan.perception.cloud import PerceptionError
from seeplan.perception.models import ModelDatabase
from seeplan.perception.recognize import Recognition
from seeplan.perception.scene import ScenePlanning, scene_problem
from seeplan.strategies import Options, StrategyResult
from seeplan.world.catalogue import Catalogue
from seeplan.world.loader import InstanceError
from seeplan.world.reach import ReachRelation
from seeplan.world.shapes import Shape
from seeplan.world.stability import StabilityRelation
from seeplan.world.task import Problem


class StageError(RuntimeError):
    """A failure in one stage of the chain; ``str()`` names the stage and the cause."""

    def __init__(self, stage: str, cause: str, timed_out: bool = False) -> None:
        super().__init__(f"{stage}: {cause}")
        self.stage = stage
        self.timed_out = timed_out  # the run's time ran out in this stage (exit 1, status timeout)


@dataclass
class Query:
    object: str
    recognition: Recognition

    def to_json(self) -> dict:
        r = self.recognition
        return {"object": self.object, "shape": r.shape, "confidence": round(r.confidence, 3),
                "time_s": round(r.time_s, 4)}


@dataclass
class Solved:
    scene: Path
    planning: ScenePlanning
    result: StrategyResult
    queries: list[Query] = field(default_factory=list)
    db: ModelDatabase | None = None
    time_s: float = 0.0
    corrections: list[Correction] = field(default_factory=list)
    corrected_problem: Problem | None = None  # planned from, when recognition corrected the state

    @property
    def status(self):
        return self.result.status

    @property
    def plans(self) -> list:
        """The plans found (``seeplan.world.task.Plan``)."""
        return [jp.plan for jp in self.result.plans]

    @property
    def stats(self) -> StrategyResult:
        return self.result

    @property
    def planned(self) -> Problem:
        """The problem the plans start from: the perceived one, corrected."""
        return self.corrected_problem or self.planning.problem

    def recognised(self) -> dict[str, Shape]:
        cat = self.planning.problem.catalogue
        return {q.object: cat.shape(q.recognition.shape) for q in self.queries}

    def to_json(self) -> dict:
        return {
            "scene": str(self.scene),
            "perception": self.planning.perception.to_json(),
            "queries": [q.to_json() for q in self.queries],
            "corrections": [c.to_json() for c in self.corrections],
            "instance": self.planning.problem.name,
            **self.result.to_json(),
        }


def solve(
    scene: Path,
    task: Path | None,
    strategy: str,
    options: Options,
    db_loader: Callable[[Catalogue], ModelDatabase],
    prior: str | None = None,
    on_query: Callable[[Query], None] | None = None,
    on_perceived: Callable[[ScenePlanning], None] | None = None,
    *,
    topic: str | None = None, index: int | None = None, camera: Path | None = None,
    recognizer: Callable | None = None, recognizer_timeout: float | None = None,
    catalogue: Catalogue | None = None, stability: StabilityRelation | None = None,
    reach: ReachRelation | None = None,
) -> Solved:
    """Perceive ``scene`` (a scene folder, or a bag's frame with ``camera``)
    with ``catalogue``'s shapes, then plan with ``strategy`` and the recognition oracle."""
    start = time.perf_counter()
    try:
        sp = scene_problem(scene, task, topic=topic, index=index, camera=camera, catalogue=catalogue,
                           stability=stability)
    except InstanceError as e:
        raise StageError("task", str(e)) from None
    except PerceptionError as e:
        raise StageError("perception", str(e)) from None
    if reach is not None:
        sp = replace(sp, problem=sp.problem.under(reach))
    if on_perceived is not None:
        on_perceived(sp)
    return solve_perceived(sp, strategy, options, db_loader, prior, on_query, recognizer=recognizer,
                           recognizer_timeout=recognizer_timeout, scene=scene, start=start)


def solve_perceived(
    sp: ScenePlanning,
    strategy: str,
    options: Options,
    db_loader: Callable[[Catalogue], ModelDatabase],
    prior: str | None = None,
    on_query: Callable[[Query], None] | None = None,
    *,
    recognizer: Callable | None = None,
    recognizer_timeout: float | None = None,
    scene: Path | None = None,
    start: float | None = None,
) -> Solved:
    """Plan from a perceived scene (its problem carries the stability
    relation) with ``strategy``, recognising on demand (with the model
    database of the scene's catalogue, ``db_loader(catalogue)``); ``prior``
    names the candidate prior (None: ``options.prior``)."""
    start = time.perf_counter() if start is None else start
    try:
        db = db_loader(sp.problem.catalogue)
    except (OSError, ValueError) as e:
        raise StageError("recognition", f"model database: {e}") from None
    queries: list[Query] = []

    def log(obj: str, rec: Recognition) -> None:
        q = Query(obj, rec)
        queries.append(q)
        if on_query is not None:
            on_query(q)

    if recognizer is not None:
        source: RecognitionSource | PluginSource = PluginSource(sp.perception, recognizer, sp.problem.catalogue,
                                                                on_result=log, timeout=options.timeout,
                                                                per_answer=recognizer_timeout)
    else:
        source = RecognitionSource(sp.perception, db, on_result=log)
    problem = sp.problem
    truth = sp.truth
    if strategy == "none" and truth is None:
        judge = RecognitionSource(sp.perception, db)  # NONE's statistics only, uncounted
        truth = {o: judge.recognise(o) for o in problem.objects}
    if prior is not None:
        options = replace(options, prior=scene_prior(prior, sp.perception, sp.problem.catalogue))
    try:
        planned = plan_with(strategy, problem, source, options, truth=truth, correct=True)
    except PluginError as e:
        raise StageError("recognition", str(e), e.timed_out) from None
    except RuntimeError as e:
        raise StageError("planning", str(e)) from None
    result, problem, fixes = planned.result, planned.problem, planned.corrections
    return Solved(scene or Path(sp.perception.cloud.source), sp, result, queries, db,
                  time.perf_counter() - start, fixes, problem if fixes else None)
