"""The Python API: a small facade over the pipeline, for notebooks and ROS
nodes.  Results are dataclasses whose ``to_json()`` is the CLI's JSON; the
CLI's ``plan`` and ``solve`` print exactly these.

    import seeplan
    inst = seeplan.load_instance("instance1")
    res = seeplan.plan(inst, strategy="int")
    frame = seeplan.read_frame("scene/")            # scene folder, PCD/PLY, or a bag (topic=…)
    seen = seeplan.perceive(frame, task="scene/task.yaml")
    out = seeplan.solve(seen, strategy="int", recognizer=my_net)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from seeplan.endtoend.solve import Solved, solve_perceived
from seeplan.feasibility.judge import TruthJudge
from seeplan.feasibility.oracle import GroundTruth, Oracle
from seeplan.feasibility.priors import simple_prior
from seeplan.perception.io import Cloud, calibrated, read_input
from seeplan.perception.scene import ScenePlanning
from seeplan.planning.planner import Status
from seeplan.strategies import Options, StrategyResult, run_strategy
from seeplan.world.loader import load_instance as _load_instance
from seeplan.world.task import Instance, Plan, Problem


@dataclass
class PlanResult:
    """What ``plan`` found for an instance."""

    problem: Problem
    result: StrategyResult
    explanation: dict | None = field(default=None)

    @property
    def status(self) -> Status:
        return self.result.status

    @property
    def plans(self) -> list[Plan]:
        return [jp.plan for jp in self.result.plans]

    @property
    def stats(self) -> StrategyResult:
        return self.result

    def to_json(self) -> dict[str, Any]:
        r = self.result
        out = {"instance": self.problem.name, "strategy": r.strategy, "prior": r.prior,
               "status": r.status.value, "plans": [p.to_dict() for p in r.plans],
               "rejected": [p.to_dict() for p in r.rejected], "stats": r.stats_dict()}
        return {**out, "explanation": self.explanation} if self.explanation is not None else out


def load_instance(name_or_path: str | Path) -> Instance:
    """An instance file, or a packaged instance by name (``instance1`` …)."""
    return _load_instance(name_or_path)


def plan(instance: Instance | str | Path, strategy: str = "pre", plans: int = 1, *, prior: str = "catalogue",
         seed: int = 0, timeout: float | None = None, max_steps: int | None = None, rejected: int = 20,
         query_latency: float = 0.0, restart: bool = False, explain: bool = False) -> PlanResult:
    """Shortest plans for an instance (its true shapes answer the queries)."""
    inst = instance if isinstance(instance, Instance) else _load_instance(instance)
    options = Options(n_plans=plans, max_steps=max_steps, timeout=timeout, seed=seed, restart=restart,
                      rejected=rejected, prior=simple_prior(prior))
    oracle = Oracle(GroundTruth(inst.shapes, latency=query_latency))
    result = run_strategy(strategy, inst.problem, oracle, options, TruthJudge(inst.problem, inst.shapes))
    problem = replace(inst.problem, max_steps=options.steps(inst.problem))
    return PlanResult(problem, result, explain_result(problem, result) if explain else None)


def explain_result(problem: Problem, result: StrategyResult) -> dict | None:
    """Why there is no plan: None unless the status is no_plan.  Only the
    checks the strategy decided count; unseen shapes are named."""
    from seeplan.planning.explain import explain

    if result.status is not Status.NO_PLAN:
        return None
    kn = result.knowledge
    if kn is None or result.strategy == "none":
        return explain(problem, lambda b: None, lambda o: None, problem.objects).to_json()
    unseen = [o for o in problem.objects if not kn.oracle.knows(o)]
    return explain(problem, kn.decide, kn.candidates, unseen).to_json()


def read_frame(path: str | Path, *, topic: str | None = None, index: int | None = None,
               camera: str | Path | None = None) -> Cloud:
    """A frame: a scene folder, a PCD/PLY cloud, or a message of a ROS bag
    (calibrated by a ``camera.json`` when given)."""
    cloud = read_input(Path(path), topic, index)
    return calibrated(cloud, Path(camera)) if camera is not None else cloud


def perceive(frame: Cloud | str | Path, task: str | Path | None = None) -> ScenePlanning:
    """Bottom-up perception of a frame with its task file (a scene folder's
    ``task.yaml`` by default): the initial state to plan from."""
    from seeplan.perception.associate import load_task
    from seeplan.perception.perceive import perceive as bottom_up
    from seeplan.perception.perceive import to_problem
    from seeplan.perception.scene import truth_shapes

    if not isinstance(frame, Cloud):
        folder = Path(frame)
        task = task if task is not None else folder / "task.yaml"
        frame = read_frame(folder)
    spec = load_task(Path(task)) if task is not None else None
    if spec is None:
        raise ValueError("perceive needs a task file (task=...) to name the task objects and the goal")
    seen = bottom_up(frame, spec)
    source = Path(frame.source)
    return ScenePlanning(to_problem(seen, spec, frame.source), seen, spec,
                         truth_shapes(source, seen) if source.is_dir() else None)


def solve(seen: ScenePlanning, strategy: str = "int", plans: int = 1, *, recognizer: Callable | None = None,
          prior: str = "catalogue", seed: int = 0, timeout: float | None = None, rejected: int = 20) -> Solved:
    """Plan from a perceived scene, recognising on demand (the built-in
    recognition, or ``recognizer(cluster, candidates) -> (shape, confidence)``)."""
    from seeplan.perception import models

    options = Options(n_plans=plans, timeout=timeout, seed=seed, rejected=rejected)
    return solve_perceived(seen, strategy, options, models.get, prior, recognizer=recognizer)
