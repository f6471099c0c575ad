"""Why a check fails, in one sentence with the figures that decided it.

The sentence follows the rule of :mod:`seeplan.world.geometry` clause by
clause, in its order: the lower offers no top; the upper has no contact
face; the overlap against ``min_overlap``; the tipping angle against
``min_tip_deg``; a blocker's height against the reach clearance.  When a
prior decided the check without every shape, the sentence says so.  Under a
measured stability relation, a stack check's sentence gives the placements
that stood in MuJoCo, and a carry check's the towers that stood with the
load it would bear.
"""

from __future__ import annotations

from collections.abc import Sequence

from seeplan.world.checks import Blocks, Candidates, CarryCheck, Check, Raised, ReachCheck, StackCheck
from seeplan.world.geometry import Thresholds, stack_verdict
from seeplan.world.reach import LEVEL_WORDS, leveled, turned
from seeplan.world.shapes import Orientation, Shape
from seeplan.world.stability import needed


def _pose(r: Orientation) -> str:
    return "standing" if r is Orientation.VERT else f"lying along {r.value[-1]}"


def _named(obj: str, shapes: Sequence[Shape] | None, r: Orientation) -> str:
    if shapes and len(shapes) == 1:
        return f"{obj} ({shapes[0].name}, {_pose(r)})"
    return f"{obj} ({_pose(r)}, shape not looked at)"


def _measured(c: StackCheck, u: Shape, lo: Shape, th: Thresholds) -> str:
    upper, lower = _named(c.upper, [u], c.r_upper), _named(c.lower, [lo], c.r_lower)
    rel = th.stability
    stood, trials = rel.measured(u.name, c.r_upper, lo.name, c.r_lower)
    if rel.stands(u.name, c.r_upper, lo.name, c.r_lower):
        return f"{upper} rests stably on {lower}: {stood} of {trials} placements stood in MuJoCo"  # not failing
    return (f"{upper} does not stay on {lower}: {stood} of {trials} placements stood in MuJoCo, fewer than "
            f"{needed(trials, rel.min_share)} ({rel.min_share:.0%}; stability relation {rel.name})")


def _stack(c: StackCheck, u: Shape, lo: Shape, th: Thresholds) -> str:
    if not th.stability.is_rule:
        return _measured(c, u, lo, th)
    upper, lower = _named(c.upper, [u], c.r_upper), _named(c.lower, [lo], c.r_lower)
    v = stack_verdict(u, c.r_upper, lo, c.r_lower, th)
    (ux, uy), (lx, ly) = v.upper_footprint, v.lower_footprint
    if v.cause == "no_top":
        return f"{lower} offers no top, so {c.upper} cannot stand on it"
    if v.cause == "no_contact":
        return f"{upper} has no contact face: a round object lying rolls"
    if v.cause == "overlap":
        return (f"{upper} overlaps {lower} by {v.overlap:.2f} of its {ux:g}×{uy:g} mm footprint "
                f"(on {lx:g}×{ly:g} mm), below {th.min_overlap:g}")
    if v.cause == "stable":
        return f"{upper} rests stably on {lower}"  # not a failing check
    return (f"{upper} would tip on {lower}: tipping angle {v.tip_deg:.1f}° ({v.height_mm:g} mm high on a "
            f"{v.side_mm:g} mm side), below {th.min_tip_deg:g}°")


def _carry(c: CarryCheck, candidates: Candidates, th: Thresholds) -> str:
    xs = candidates(c.obj)
    ys = candidates(c.support) if c.support is not None else None
    where = "on the table" if c.support is None or c.r_support is None else f"on {_named(c.support, ys, c.r_support)}"
    text = f"{_named(c.obj, xs, c.r_obj)} {where} cannot bear {c.load} object{'s' * (c.load > 1)} above it"
    if xs and len(xs) == 1 and (c.support is None or (ys and len(ys) == 1)) and th.stability.has_loads:
        cap = th.stability.bears(xs[0].name, c.r_obj, ys[0].name if ys and c.support else None, c.r_support)
        bore = "any load" if cap is None else f"at most {cap}" if cap else "nothing"
        text += f": in MuJoCo's towers it bore {bore} (stability relation {th.stability.name})"
    return text


def _reach_measured(check: ReachCheck | Blocks, candidates: Candidates, th: Thresholds) -> str:
    assert check.part is not None and check.r_part is not None
    bs, ps = candidates(check.blocker), candidates(check.part)
    base = turned(check.side)[0].removeprefix("diagonal_")
    side = "in front" if base == "front" else f"on the {base.replace('_', ' ')} side"
    level = leveled(check.side)[1]
    side += f", raised ({LEVEL_WORDS[level]})" if level else ""
    text = (f"{_named(check.blocker, bs, check.r_blocker)} stands {side} of the reached cell, where the hand "
            f"holds {_named(check.part, ps, check.r_part)}")
    if level:
        text += (f": raised, it is judged by the orientations alone (in MuJoCo a part lying {check.r_blocker.value} "
                 f"there blocks some part lying {check.r_part.value}; reach relation {th.reach.name})")
    elif bs and ps and len(bs) == 1 and len(ps) == 1 and not th.reach.is_rule:
        touched, trials = th.reach.measured(bs[0].name, check.r_blocker, ps[0].name, check.r_part, check.side)
        text += f": the hand touched it in {touched} of {trials} reaches in MuJoCo (reach relation {th.reach.name})"
    else:
        text += ": the hand touches it whatever their shapes"
    if isinstance(check, ReachCheck):
        text += f"; reaching {check.target} ({check.c_target}) is blocked"
    return text


def reason(check: Check | Blocks | Raised, candidates: Candidates, th: Thresholds) -> str:
    """The sentence for a failing check, from the shapes it was decided with
    (one each when known; several when a prior decided it)."""
    if isinstance(check, CarryCheck):
        return _carry(check, candidates, th)
    if isinstance(check, Raised):
        base = turned(check.side)[0].removeprefix("diagonal_").replace("_", " ")
        return (f"a part lying {check.r_blocker.value} raised ({LEVEL_WORDS[leveled(check.side)[1]]}) "
                f"on the {base} side blocks the hand holding a part lying {check.r_part.value}, whatever their shapes")
    if isinstance(check, (ReachCheck, Blocks)) and check.part is not None and check.r_part is not None:
        return _reach_measured(check, candidates, th)
    if isinstance(check, (ReachCheck, Blocks)):
        b = check.blocker
        shapes = candidates(b)
        if shapes and len(shapes) == 1:
            h = shapes[0].height(check.r_blocker)
            text = f"{_named(b, shapes, check.r_blocker)}, {h:g} mm high, is taller than the {th.reach_clearance_mm:g} mm clearance"
        else:
            text = (f"{_named(b, shapes, check.r_blocker)} is taller than the {th.reach_clearance_mm:g} mm clearance "
                    "whatever its shape")
        if isinstance(check, ReachCheck):
            text += f" and stands in front of {check.target} ({check.c_target}): it blocks the reach"
        return text
    u, lo = candidates(check.upper), candidates(check.lower)
    if u and lo and len(u) == 1 and len(lo) == 1:
        return _stack(check, u[0], lo[0], th)
    if th.stability.is_rule and lo and len(lo) == 1 and not lo[0].offers_top(check.r_lower):
        return f"{_named(check.lower, lo, check.r_lower)} offers no top, whatever {check.upper} is"
    if th.stability.is_rule and u and len(u) == 1 and not u[0].has_contact_face(check.r_upper):
        return f"{_named(check.upper, u, check.r_upper)} has no contact face, whatever {check.lower} is"
    return (f"nothing {_pose(check.r_upper)} rests on anything {_pose(check.r_lower)}, whatever their shapes: "
            f"{_named(check.upper, u, check.r_upper)} on {_named(check.lower, lo, check.r_lower)}")


def objects_of(check: Check | Blocks | Raised) -> list[str]:
    if isinstance(check, StackCheck):
        return [check.upper, check.lower]
    if isinstance(check, ReachCheck):
        return [check.blocker, check.target] + ([check.part] if check.part not in (None, check.target) else [])
    return list(check.needs)


def kind_of(check: Check | Blocks | Raised) -> str:
    if isinstance(check, CarryCheck):
        return check.kind
    return "unstackable" if isinstance(check, StackCheck) else "reach_blocked"


def why_entry(step: int | None, check: Check | Blocks | Raised, candidates: Candidates, th: Thresholds) -> dict:
    """``{step, check, objects, reason}`` (no ``step`` for a lifted check)."""
    out = {"check": kind_of(check), "objects": objects_of(check), "reason": reason(check, candidates, th)}
    return {"step": step, **out} if step is not None else out
