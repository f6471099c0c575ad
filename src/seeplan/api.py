"""The Python API: a small facade over the pipeline, for notebooks and ROS
nodes.  Results are dataclasses whose ``to_json()`` is the CLI's JSON; the
CLI's ``plan``, ``solve`` and ``perceive`` go through these functions.

    import seeplan
    cat = seeplan.load_catalogue("my-lab.yaml")     # or seeplan.ROBOCUP
    frame = seeplan.read_frame("scene/")            # scene folder, PCD/PLY, or a bag (topic=…)
    seen = seeplan.perceive(frame, task="scene/task.yaml", catalogue=cat)
    out = seeplan.solve(seen, strategy="int", recognizer=my_net)
    inst = seeplan.load_instance("instance1")
    res = seeplan.plan(inst, strategy="int")

A catalogue is a value: ``catalogue=`` applies to that call only, and an
instance or a perceived scene carries the catalogue it was read with
(``inst.catalogue``), which every later step uses.  Nothing is process-wide.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from seeplan.endtoend.faults import FaultError, Faults, parse_faults
from seeplan.endtoend.instance import UnknownShapes, plan_instance
from seeplan.feasibility.knowledge import Knowledge
from seeplan.feasibility.oracle import GroundTruth, Oracle
from seeplan.feasibility.priors import simple_prior
from seeplan.perception.cloud import Cloud, PerceptionError
from seeplan.perception.io import calibrated, read_input
from seeplan.planning.explain import explain
from seeplan.planning.status import Status
from seeplan.strategies import STRATEGIES, Options, StrategyResult
from seeplan.world.catalogue import Catalogue, CatalogueError, packaged_catalogue
from seeplan.world.catalogue import load_catalogue as _load_catalogue
from seeplan.world.loader import InstanceError
from seeplan.world.loader import load_instance as _load_instance
from seeplan.world.reach import RULE as REACH_RULE
from seeplan.world.reach import ReachError, ReachRelation, load_reach, packaged_reach
from seeplan.world.stability import RULE, RelationError, StabilityRelation, load_relation, packaged_relation
from seeplan.world.task import Instance, Plan, Problem

if TYPE_CHECKING:  # pragma: no cover
    from seeplan.endtoend.record import Episode, Step
    from seeplan.endtoend.solve import Query, Solved, StageError  # noqa: F401
    from seeplan.perception import models
    from seeplan.perception.associate import TaskSpec
    from seeplan.perception.perceive import Perception
    from seeplan.perception.scene import ScenePlanning

# Open3D, matplotlib and MuJoCo load only when a call needs them (perception,
# recognition, the loop): ``plan`` and ``--help`` stay fast.  These names are
# the API's all the same, read on first use.
_LAZY = {"Episode": "seeplan.endtoend.record", "Step": "seeplan.endtoend.record",
         "Query": "seeplan.endtoend.solve", "Solved": "seeplan.endtoend.solve",
         "StageError": "seeplan.endtoend.solve", "TaskSpec": "seeplan.perception.associate",
         "Perception": "seeplan.perception.perceive", "ScenePlanning": "seeplan.perception.scene"}

__all__ = ["Catalogue", "CatalogueError", "Episode", "FaultError", "Faults", "InstanceError", "Options", "PerceptionError", "PlanResult",
           "Query", "ReachError", "ReachRelation", "RelationError", "Solved", "StabilityRelation", "StabilityUnavailable", "StageError", "Status",
           "UnknownShapes", "bottom_up", "explain_result", "load_catalogue", "load_instance", "perceive", "plan",
           "reach_relation", "read_frame", "run", "solve", "solve_scene", "stability_relation"]


def load_catalogue(path: str | Path) -> Catalogue:
    """A catalogue file (raises ``CatalogueError``, one line naming the file
    and the field; a mesh that is unreadable or not watertight included)."""
    cat = _load_catalogue(path)
    if any(s.body.kind == "mesh" for s in cat.shapes.values()):
        from seeplan.scenes.meshes import MeshError, check_meshes  # lazy: Open3D

        try:
            check_meshes(cat.shapes.values())
        except MeshError as e:
            raise CatalogueError(str(e)) from None
    return cat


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
        out = {"instance": self.problem.name, **self.result.to_json()}
        return {**out, "explanation": self.explanation} if self.explanation is not None else out


class StabilityUnavailable(RuntimeError):
    """The physics relation of a catalogue without one shipped needs MuJoCo to measure it (one line)."""


Stability = str | Path | StabilityRelation


def stability_relation(stability: Stability, catalogue: Catalogue,
                       progress: Callable[[int, int], None] | None = None) -> StabilityRelation:
    """``rule``, ``physics`` (shipped for the packaged catalogue; else measured
    once in MuJoCo and cached) or a ``relation.json`` path, for ``catalogue``."""
    if isinstance(stability, StabilityRelation):
        return stability
    if str(stability) == "rule":
        return RULE
    if str(stability) == "physics":
        return _physics(catalogue, packaged_relation, "physics.table", "physics_relation", "relation", progress)
    return load_relation(Path(stability), catalogue)


_R = TypeVar("_R", StabilityRelation, ReachRelation)


def _physics(catalogue: Catalogue, shipped: Callable[[Catalogue], _R | None], module: str, measure: str, what: str,
             progress: Callable[[int, int], None] | None) -> _R:
    """A relation measured in MuJoCo: the one shipped for ``catalogue``, else ``seeplan.<module>.<measure>``
    (measured once and cached), which needs MuJoCo."""
    found = shipped(catalogue)
    if found is not None:
        return found
    try:
        import mujoco  # noqa: F401  (lazy: the optional physics extra measures a new catalogue)
    except ImportError:
        raise StabilityUnavailable(f"catalogue {catalogue.name!r} has no measured {what} yet; measuring "
                                   "it needs MuJoCo: pip install 'seeplan[physics]'") from None
    measured: _R = getattr(importlib.import_module(f"seeplan.{module}"), measure)(catalogue, progress)
    return measured


Reach = str | Path | ReachRelation


def reach_relation(reach: Reach, catalogue: Catalogue,
                   progress: Callable[[int, int], None] | None = None) -> ReachRelation:
    """``rule`` (the paper's 60 mm), ``physics`` (measured with the hand in MuJoCo: shipped for the
    packaged catalogue; else measured once and cached) or a ``reach.json`` path, for ``catalogue``."""
    if isinstance(reach, ReachRelation):
        return reach
    if str(reach) == "rule":
        return REACH_RULE
    if str(reach) == "physics":
        return _physics(catalogue, packaged_reach, "physics.reach", "physics_reach", "reach relation", progress)
    return load_reach(Path(reach), catalogue)


def load_instance(name_or_path: str | Path, *, catalogue: Catalogue | None = None) -> Instance:
    """An instance file, or a packaged instance by name (``instance1`` …),
    its shape names read in ``catalogue`` (default: the packaged one)."""
    return _load_instance(name_or_path, _catalogue_arg(catalogue))


def _strategy(name: str) -> str:
    if name not in STRATEGIES:
        raise ValueError(f"unknown strategy {name!r} (known: {', '.join(STRATEGIES)})")
    return name


def _anytime(anytime: bool, strategy: str, plans: int, planner: str) -> None:
    """ValueError (one line) for ``anytime=True`` with what it does not support."""
    from seeplan.strategies.base import ANYTIME

    if anytime and (strategy not in ANYTIME or plans != 1 or planner != "clingo"):
        raise ValueError(f"anytime=True takes strategy {', '.join(ANYTIME)}, plans=1 and planner='clingo' "
                         f"(got {strategy!r}, {plans}, {planner!r})")


_RANGES = {"n_plans": (1, 10**7), "seed": (0, 2**31 - 1), "max_steps": (0, 50), "rejected": (0, 10**6)}


def _whole(name: str, value: Any, lo: int, hi: int) -> None:
    """TypeError unless ``value`` is an int (not a bool), ValueError unless ``lo <= value <= hi``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{name} must be an int, not {type(value).__name__} {value!r}")
    if not lo <= value <= hi:
        raise ValueError(f"{name} must be {lo}..{hi}, not {value}")


def _seconds(name: str, value: Any, positive: bool = False) -> None:
    """TypeError unless a number, ValueError unless finite and not negative (``positive``: > 0)."""
    import math

    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TypeError(f"{name} must be a number of seconds, not {type(value).__name__} {value!r}")
    if not math.isfinite(value) or value < 0 or (positive and value == 0):
        raise ValueError(f"{name} must be {'positive' if positive else 'finite, not negative'} seconds, not {value!r}")


def _checked(o: Options) -> Options:
    """``o`` when every field is in its range (the command line's ranges), else a TypeError or
    ValueError naming the argument."""
    for field_name, (lo, hi) in _RANGES.items():
        value = getattr(o, field_name)
        if value is not None:
            _whole("plans" if field_name == "n_plans" else field_name, value, lo, hi)
    if o.timeout is not None:
        _seconds("timeout", o.timeout)
    return o


def _catalogue_arg(catalogue: Any) -> Catalogue | None:
    if catalogue is not None and not isinstance(catalogue, Catalogue):
        raise TypeError(f"catalogue= takes a Catalogue (seeplan.load_catalogue(path) or seeplan.ROBOCUP), "
                        f"not {type(catalogue).__name__} {catalogue!r}")
    return catalogue


def _options(options: Options | None, **given: Any) -> Options:
    """``options`` as given, or the same :class:`Options` built from the keywords that are set
    (``plans`` is ``n_plans``; a prior may be named); ValueError (one line) for both."""
    named = {k: v for k, v in given.items() if v is not None}
    if options is not None:
        if named:
            raise ValueError(f"give options= or the keywords ({', '.join(sorted(named))}), not both")
        return _checked(options)
    if "plans" in named:
        named["n_plans"] = named.pop("plans")
    if isinstance(named.get("prior"), str):
        named["prior"] = simple_prior(named["prior"])
    return _checked(Options(**named))


def plan(instance: Instance | str | Path, strategy: str = "int", plans: int | None = None, *,
         options: Options | None = None, prior: str | None = None, seed: int | None = None,
         timeout: float | None = None, max_steps: int | None = None, rejected: int | None = None,
         restart: bool | None = None, planner: str | None = None,
         progress: Callable[[StrategyResult], None] | None = None, levers: bool | None = None,
         anytime: bool | None = None, query_latency: float = 0.0, explain: bool = False,
         catalogue: Catalogue | None = None, stability: Stability = "physics",
         reach: Reach | None = None) -> PlanResult:
    """Shortest plans for an instance (its true shapes answer the queries).
    ``options``: the strategy's inputs (:class:`Options`); the keywords ``plans``, ``prior``,
    ``seed``, ``timeout``, ``max_steps``, ``rejected``, ``restart``, ``planner``, ``progress``,
    ``levers`` and ``anytime`` are a convenience that builds the same ``Options`` (give one or
    the other).  ``catalogue`` reads a file or packaged name with that catalogue; an
    ``Instance`` carries its own.  ``stability``: what decides stack checks
    (:func:`stability_relation`); ``reach``: what decides reach checks (:func:`reach_relation`;
    default ``physics``).  ``planner``: clingo, or a PDDL peer (fd,
    symk) for none and pre (and filt with symk).  ``progress(result)`` is
    called after each plan.  ``levers=False``: clingo's bare encoding, for comparison.
    ``anytime=True``: a feasible plan fast, then shorter ones until the shortest is proven or
    ``timeout`` (strategies none, pre and int; ``plans=1``): ``result.anytime`` holds each plan's
    length and time and the proven lower bound, ``result.best`` the shortest found."""
    _strategy(strategy)
    opts = _options(options, plans=plans, prior=prior, seed=seed, timeout=timeout, max_steps=max_steps,
                    rejected=rejected, restart=restart, planner=planner, progress=progress, levers=levers,
                    anytime=anytime)
    _anytime(opts.anytime, strategy, opts.n_plans, opts.planner)
    _catalogue_arg(catalogue)
    if isinstance(instance, Instance):
        if catalogue is not None and catalogue != instance.catalogue:
            raise ValueError(f"{instance.name} was read with catalogue {instance.catalogue.name!r}, "
                             f"not {catalogue.name!r}: load it with catalogue=")
        inst = instance
    else:
        inst = _load_instance(instance, _catalogue_arg(catalogue))
    reach = reach if reach is not None else "physics"
    inst = inst.under(stability_relation(stability, inst.catalogue)).under(reach_relation(reach, inst.catalogue))
    result = plan_instance(inst, strategy, opts, query_latency)
    problem = replace(inst.problem, max_steps=opts.steps(inst.problem))
    return PlanResult(problem, result, explain_result(problem, result) if explain else None)


def explain_result(problem: Problem, result: StrategyResult) -> dict | None:
    """Why there is no plan: None unless the status is no_plan.  Only the
    checks the strategy decided count; unseen shapes are named."""
    if result.status is not Status.NO_PLAN:
        return None
    if result.strategy == "none" or result.candidate_prior is None:
        return explain(problem, lambda b: None, lambda o: None, problem.objects).to_json()
    known = result.known
    kn = Knowledge(Oracle(GroundTruth(known), given=known), problem.thresholds, result.candidate_prior,
                   problem.catalogue)
    unseen = [o for o in problem.objects if o not in known]
    return explain(problem, kn.decide, kn.candidates, unseen).to_json()


def read_frame(path: str | Path, *, topic: str | None = None, index: int | None = None,
               camera: str | Path | None = None) -> Cloud:
    """A frame: a scene folder, a PCD/PLY cloud, or a message of a ROS bag
    (calibrated by a ``camera.json`` when given)."""
    cloud = read_input(Path(path), topic, index)
    return calibrated(cloud, Path(camera)) if camera is not None else cloud


def _task(task: str | Path | TaskSpec | None) -> TaskSpec | None:
    from seeplan.perception.associate import load_task  # lazy: Open3D

    return load_task(Path(task)) if isinstance(task, str | Path) else task


def bottom_up(frame: Cloud, task: str | Path | TaskSpec | None = None) -> Perception:
    """Bottom-up perception alone: the support, the objects with their cells
    and orientations, named by the task (a task file or a loaded one) when
    given, else ``obj…``."""
    from seeplan.perception.perceive import perceive as _bottom_up  # lazy: Open3D

    return _bottom_up(frame, _task(task))


def perceive(frame: Cloud | str | Path, task: str | Path | TaskSpec | None = None, *,
             catalogue: Catalogue | None = None) -> ScenePlanning:
    """Bottom-up perception of a frame with its task file (a scene folder's
    ``task.yaml`` by default): the initial state to plan from, a problem of
    ``catalogue``'s shapes (default: the packaged ones)."""
    from seeplan.perception.perceive import perceive as _bottom_up  # lazy: Open3D
    from seeplan.perception.perceive import to_problem
    from seeplan.perception.scene import ScenePlanning, truth_shapes

    cat = catalogue or packaged_catalogue()
    if not isinstance(frame, Cloud):
        folder = Path(frame)
        task = task if task is not None else folder / "task.yaml"
        frame = read_frame(folder)
    spec = _task(task)
    if spec is None:
        raise ValueError("perceive needs a task file (task=...) to name the task objects and the goal")
    seen = _bottom_up(frame, spec, cat)
    source = Path(frame.source)
    return ScenePlanning(to_problem(seen, spec, frame.source, cat), seen, spec,
                         truth_shapes(source, seen, cat) if source.is_dir() else None)


def solve_scene(scene: str | Path, task: str | Path | None = None, strategy: str = "int",
                options: Options | None = None, *, prior: str | None = None,
                on_query: Callable[[Query], None] | None = None,
                on_perceived: Callable[[ScenePlanning], None] | None = None,
                topic: str | None = None, index: int | None = None, camera: str | Path | None = None,
                recognizer: Callable | None = None, recognizer_timeout: float | None = None,
                db_loader: Callable[[Catalogue], models.ModelDatabase] | None = None,
                catalogue: Catalogue | None = None, stability: Stability = "physics",
                reach: Reach = "physics") -> Solved:
    """``seeplan solve`` as a call: perceive a scene folder (or a bag's frame
    with ``camera``), plan, recognise on demand; ``on_query`` and
    ``on_perceived`` see the stages as they happen.  ``prior`` names the
    candidate prior (``extents`` reads the scene's measures; default:
    ``options.prior``).  Raises ``StageError`` (``.stage`` and a one-line
    message) for bad input at any stage."""
    from seeplan.endtoend.solve import solve as _solve_scene  # lazy: Open3D, recognition
    from seeplan.perception import models

    return _solve_scene(Path(scene), Path(task) if task is not None else None, _strategy(strategy),
                        options or Options(), db_loader or models.get, prior, on_query, on_perceived,
                        topic=topic, index=index, camera=Path(camera) if camera is not None else None,
                        recognizer=recognizer, recognizer_timeout=recognizer_timeout, catalogue=catalogue,
                        stability=stability_relation(stability, catalogue or packaged_catalogue()),
                        reach=reach_relation(reach, catalogue or packaged_catalogue()))


def solve(seen: ScenePlanning, strategy: str = "int", plans: int | None = None, *,
          options: Options | None = None, recognizer: Callable | None = None, prior: str | None = None,
          seed: int | None = None, timeout: float | None = None, rejected: int | None = None,
          max_steps: int | None = None, planner: str | None = None, levers: bool | None = None,
          anytime: bool | None = None, stability: Stability = "physics", reach: Reach = "physics") -> Solved:
    """Plan from a perceived scene (which carries its catalogue), recognising
    on demand (the built-in recognition, or ``recognizer(cluster, candidates)
    -> (shape, confidence)``).  ``options`` or the keywords, as for :func:`plan`
    (``prior`` may also be ``extents``, the scene's measures)."""
    opts = _options(options, plans=plans, seed=seed, timeout=timeout, rejected=rejected,
                    max_steps=max_steps, planner=planner, levers=levers, anytime=anytime,
                    prior=None if prior is None else "catalogue")  # only refused beside options= here:
    # the prior is made below, for the scene (extents reads its measures)
    _anytime(opts.anytime, strategy, opts.n_plans, opts.planner)
    from seeplan.endtoend.solve import solve_perceived  # lazy: Open3D, recognition
    from seeplan.perception import models

    cat = seen.problem.catalogue
    seen = replace(seen, problem=seen.problem.under(stability_relation(stability, cat)).under(reach_relation(reach, cat)))
    name = prior if prior is not None else (None if options is not None else "catalogue")
    return solve_perceived(seen, _strategy(strategy), opts, models.get, name, recognizer=recognizer)


def run(instance: Instance | str | Path, strategy: str = "int", *, prior: str = "catalogue",
        stability: Stability = "physics", reach: Reach = "physics", faults: str | Faults = "none", seed: int = 0,
        max_replans: int = 10,
        closed: bool = True, timeout: float = 300.0, recognizer: Callable | None = None,
        recognizer_timeout: float = 10.0, catalogue: Catalogue | None = None,
        db_loader: Callable[[Catalogue], models.ModelDatabase] | None = None,
        on_step: Callable[[Step], None] | None = None,
        on_look: Callable[[int, Perception], None] | None = None,
        anytime: bool = False, plan_timeout: float | None = None) -> Episode:
    """``seeplan run`` as a call: one episode of the robot's loop in MuJoCo
    (sense, plan, act, look again, replan), or the open-loop baseline
    (``closed=False``).  ``faults``: ``recognition=P,placement=MM[,DEG],knock=K,drop=P``.
    ``plan_timeout``: seconds each planning call may take (default: the episode's time left; with
    ``anytime``, 5 s, and the shortest plan found by then is carried out).
    Raises ``FaultError`` for a bad fault list, ``PluginError`` for a recognizer that breaks."""
    from seeplan.endtoend.loop import run_episode  # lazy: MuJoCo, Open3D
    from seeplan.endtoend.record import LoopSettings
    from seeplan.perception import models

    _strategy(strategy)
    _anytime(anytime, strategy, 1, "clingo")
    if plan_timeout is not None:
        _seconds("plan_timeout", plan_timeout, positive=True)
    _whole("seed", seed, 0, 2**31 - 1)
    _whole("max_replans", max_replans, 0, 1000)
    _seconds("timeout", timeout)
    _seconds("recognizer_timeout", recognizer_timeout, positive=True)
    inst = instance if isinstance(instance, Instance) else _load_instance(instance, _catalogue_arg(catalogue))
    if inst.unknown_shapes:
        raise ValueError(f"{inst.name}: the simulated world needs every true shape; unknown: "
                         f"{', '.join(inst.unknown_shapes)}")
    relation = stability_relation(stability, inst.catalogue)
    settings = LoopSettings(strategy=strategy, prior=prior, seed=seed, max_replans=max_replans, closed=closed,
                            timeout=timeout, recognizer=recognizer, recognizer_timeout=recognizer_timeout,
                            faults=faults if isinstance(faults, Faults) else parse_faults(faults),
                            anytime=anytime,
                            plan_timeout=plan_timeout if plan_timeout is not None else (5.0 if anytime else None))
    db = (db_loader or models.get)(inst.catalogue)
    return run_episode(inst.under(relation).under(reach_relation(reach, inst.catalogue)), settings, db, on_step,
                       on_look)


def __getattr__(name: str) -> Any:
    if name == "ROBOCUP":  # the packaged catalogue, read on first use
        return packaged_catalogue()
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'seeplan.api' has no attribute {name!r}")
