"""The faults of a robot episode: ``--faults recognition=P,placement=MM[,DEG],knock=K,drop=P``.

* ``recognition=P``: each recognition answer is replaced, with probability
  P, by a wrong shape of the catalogue (seeded);
* ``placement=MM[,DEG]``: every lift-and-place lands within ± MM of its
  target per axis and ± DEG of its yaw (DEG defaults to MM's number);
* ``knock=K``: K times per episode, between moves, a random object with
  nothing on it is moved to a random free cell or tipped over;
* ``drop=P``: a grasp fails with probability P, and the object falls at its source.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from seeplan.world.shapes import Shape


class FaultError(ValueError):
    """A bad ``--faults`` value (one line)."""


@dataclass(frozen=True)
class Faults:
    recognition: float = 0.0
    placement: tuple[float, float] = (0.0, 0.0)
    knock: int = 0
    drop: float = 0.0

    def label(self) -> str:
        parts = []
        if self.recognition:
            parts.append(f"recognition={self.recognition:g}")
        if any(self.placement):
            mm, deg = self.placement
            parts.append(f"placement={mm:g}" if mm == deg else f"placement={mm:g},{deg:g}")
        if self.knock:
            parts.append(f"knock={self.knock}")
        if self.drop:
            parts.append(f"drop={self.drop:g}")
        return ",".join(parts) or "none"

    def to_json(self) -> dict:
        return {"recognition": self.recognition, "placement": list(self.placement), "knock": self.knock,
                "drop": self.drop}


def _number(name: str, text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise FaultError(f"--faults: {name}={text!r} is not a number") from None
    if not math.isfinite(v):
        raise FaultError(f"--faults: {name}={text} is not finite")
    return v


def _probability(name: str, text: str) -> float:
    v = _number(name, text)
    if not 0.0 <= v <= 1.0:
        raise FaultError(f"--faults: {name}={text} is not a probability in [0, 1]")
    return v


def parse_faults(spec: str | None) -> Faults:
    """``none``, empty, or a comma list of NAME=VALUE (placement may carry ``,DEG``)."""
    if spec is None or spec.strip() in ("", "none"):
        return Faults()
    values: dict[str, list[str]] = {}
    last = None
    for part in (p.strip() for p in spec.split(",")):
        if "=" in part:
            last, _, v = part.partition("=")
            last = last.strip()
            if last not in ("recognition", "placement", "knock", "drop"):
                raise FaultError(f"--faults: unknown fault {last!r} (known: recognition, placement, knock, drop)")
            if last in values:
                raise FaultError(f"--faults: {last} given twice")
            values[last] = [v.strip()]
        elif last == "placement" and len(values["placement"]) == 1 and part:
            values["placement"].append(part)
        else:
            raise FaultError(f"--faults: {part!r} is not NAME=VALUE")
    f = Faults()
    if "recognition" in values:
        f = _with(f, recognition=_probability("recognition", values["recognition"][0]))
    if "drop" in values:
        f = _with(f, drop=_probability("drop", values["drop"][0]))
    if "placement" in values:
        mm = _number("placement", values["placement"][0])
        deg = _number("placement", values["placement"][1]) if len(values["placement"]) > 1 else mm
        if mm < 0 or deg < 0:
            raise FaultError(f"--faults: placement={mm:g},{deg:g} must not be negative")
        if mm > 50 or deg > 90:
            raise FaultError(f"--faults: placement={mm:g},{deg:g}: at most 50 mm and 90° (beyond that a placement is a miss, not an error)")
        f = _with(f, placement=(mm, deg))
    if "knock" in values:
        k = _number("knock", values["knock"][0])
        if k < 0 or k != int(k) or k > 100:
            raise FaultError(f"--faults: knock={values['knock'][0]} is not a count from 0 to 100")
        f = _with(f, knock=int(k))
    return f


def _with(f: Faults, **kw) -> Faults:
    from dataclasses import replace

    return replace(f, **kw)


class FaultyRecognition:
    """A shape source whose answers are, with probability ``p``, a wrong shape of the catalogue."""

    def __init__(self, source, p: float, shapes: tuple[Shape, ...], rng: np.random.Generator) -> None:
        self.source = source
        self.p = p
        self.shapes = shapes
        self.rng = rng
        self.wrong: list[str] = []

    def recognise(self, obj: str) -> Shape:
        right = self.source.recognise(obj)
        if self.p and self.rng.random() < self.p:
            others = [s for s in self.shapes if s.name != right.name]
            if others:
                self.wrong.append(obj)
                return others[int(self.rng.integers(len(others)))]
        return right
