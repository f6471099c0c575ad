"""What an experiment runs: its settings and its runs."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from seeplan.feasibility.priors import PRIORS
from seeplan.strategies import STRATEGIES
from seeplan.world.catalogue import Catalogue, packaged_catalogue
from seeplan.world.loader import packaged_instances
from seeplan.world.reach import RULE as REACH_RULE
from seeplan.world.reach import ReachRelation
from seeplan.world.stability import RULE, StabilityRelation

PERCEPTION_MODES = ("scene", "oracle")


class SettingsError(ValueError):
    """Bad experiment arguments (one line)."""


@dataclass(frozen=True)
class Settings:
    instances: tuple[str, ...] = ("instance1", "instance2", "instance3")
    strategies: tuple[str, ...] = ("none", "filt", "pre", "repl", "int")
    targets: tuple[int, ...] = (1, 100)
    runs: int = 5
    timeout: float = 2000.0
    perception: str = "scene"
    query_latency: float = 0.0
    prior: str = "catalogue"
    catalogue: Catalogue = field(default_factory=packaged_catalogue)  # travels to the workers by value
    stability: StabilityRelation = RULE  # the paper's rule: the experiment reproduces the paper
    reach: ReachRelation = REACH_RULE  # ... and its reach rule

    def __post_init__(self) -> None:
        unknown = [s for s in self.strategies if s not in STRATEGIES]
        if unknown:
            raise SettingsError(f"--strategies: unknown {', '.join(unknown)} (known: {', '.join(STRATEGIES)})")
        missing = [i for i in self.instances if i not in packaged_instances()]
        if missing:
            raise SettingsError(f"--instances: unknown {', '.join(missing)} "
                                f"(known: {', '.join(packaged_instances())})")
        if not self.instances or not self.strategies or not self.targets:
            raise SettingsError("--instances, --strategies and --targets must not be empty")
        if any(t < 1 for t in self.targets):
            raise SettingsError("--targets: each target is a number of plans >= 1")
        if any(t > 10**7 for t in self.targets):
            raise SettingsError("--targets: each target is at most 10^7 plans")
        if not 1 <= self.runs <= 1000:
            raise SettingsError("--runs must be in 1..1000")
        if not (math.isfinite(self.timeout) and 0 < self.timeout <= 1e6):
            raise SettingsError("--timeout must be a finite number of seconds in (0, 10^6]")
        if self.perception not in PERCEPTION_MODES:
            raise SettingsError(f"--perception: {self.perception!r} is not scene or oracle")
        if not (math.isfinite(self.query_latency) and 0 <= self.query_latency <= 3600):
            raise SettingsError("--query-latency must be a finite number of seconds in [0, 3600]")
        if self.query_latency and self.perception == "scene":
            raise SettingsError("--query-latency applies to --perception oracle; a scene's objects are "
                                "recognised, at recognition's own cost")
        if self.prior not in PRIORS:
            raise SettingsError(f"--prior: {self.prior!r} is not one of {', '.join(PRIORS)}")
        if self.prior == "extents" and self.perception != "scene":
            raise SettingsError("--prior extents needs --perception scene (it reads the measured sizes)")

    @staticmethod
    def quick(**over) -> Settings:
        return Settings(**{"runs": 1, "timeout": 60.0, "targets": (1, 10), **over})

    def to_json(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("catalogue", "stability", "reach")}
        return {**{k: list(v) if isinstance(v, tuple) else v for k, v in d.items()},
                "catalogue": f"{self.catalogue.name} {self.catalogue.content_hash}",
                "stability": self.stability.label(), "reach": self.reach.label()}


@dataclass(frozen=True, order=True)
class RunSpec:
    instance: str
    strategy: str
    target: int
    seed: int

    @property
    def key(self) -> tuple[str, str, int, int]:
        return (self.instance, self.strategy, self.target, self.seed)


def plan_runs(s: Settings) -> list[RunSpec]:
    """Every run, cheap cells first within an instance so results arrive early."""
    return [
        RunSpec(i, st, t, seed)
        for i in s.instances
        for t in s.targets
        for st in s.strategies
        for seed in range(s.runs)
    ]


def parse_list(text: str, what: str) -> tuple[str, ...]:
    items = tuple(dict.fromkeys(x.strip() for x in text.split(",") if x.strip()))  # each once, in order
    if not items:
        raise SettingsError(f"--{what}: give a comma-separated list")
    return items


def parse_targets(text: str) -> tuple[int, ...]:
    try:
        return tuple(dict.fromkeys(int(x) for x in parse_list(text, "targets")))
    except ValueError:
        raise SettingsError(f"--targets: {text!r} is not a comma-separated list of integers") from None
