"""The first look's columns: initial stacks cut into their objects, in order; parts lying end to
end told apart; a stack the task leaves unordered reported by name.  Tracking's columns: alike
parts end to end keep their cells; a column's top at a height its believed shape does not give
is seen, its shape in doubt, and so is a lone part's; a part touching a tower from the next
cell is seen, not swallowed by the tower."""

from __future__ import annotations

import numpy as np
import pytest

from seeplan.perception.associate import TaskSpec
from seeplan.perception.cloud import PerceptionError
from seeplan.perception.io import cloud_of_frame
from seeplan.perception.perceive import perceive, to_problem
from seeplan.scenes.scene import render_state
from seeplan.world.loader import parse_instance
from seeplan.world.shapes import Orientation
from seeplan.world.tasks import task_dict

STACK2 = """
name: stack2
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_f20_100_black, at: loc_1x1, orientation: horiz_x}
  obj2: {shape: aluprofil_f20_100_gray, at: obj1, orientation: horiz_x}
  sco1: {shape: bolt_m20_100, at: loc_3x0, orientation: vert}
goal:
  - below: [loc_3x2, obj1]
max_steps: 4
"""
STACK3 = """
name: stack3
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_s40_100_black, at: loc_2x1, orientation: horiz_y}
  obj2: {shape: aluprofil_f20_100_gray, at: obj1, orientation: horiz_y}
  obj3: {shape: nut_m30, at: obj2, orientation: vert}
  sco1: {shape: bolt_m20_100, at: loc_0x2, orientation: horiz_x}
goal:
  - below: [loc_4x0, obj1]
max_steps: 5
"""
UNNAMED = """
name: unnamed
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: nut_m30, at: loc_1x1, orientation: vert}
  sco1: {shape: aluprofil_f20_100_black, at: loc_3x1, orientation: horiz_y}
  sco2: {shape: aluprofil_f20_100_gray, at: sco1, orientation: horiz_y}
goal:
  - below: [loc_4x0, obj1]
max_steps: 3
"""
END_TO_END = """
name: ends
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_f20_100_black, at: loc_0x2, orientation: horiz_x}
  sco1: {shape: aluprofil_f20_100_black, at: loc_1x2, orientation: horiz_x}
goal:
  - below: [loc_4x0, obj1]
max_steps: 3
"""


def _cloud(inst, state=None, seed: int = 0):
    frame, camera, _ = render_state(inst, state, seed=seed)
    return cloud_of_frame(frame.color, frame.depth_mm, camera, inst.problem.grid, inst.name)


def _look(inst, state=None, seed: int = 0):
    """A later look: bottom-up perception of a rendered state, no task, no catalogue."""
    return perceive(_cloud(inst, state, seed))


def _known(p, by_cell: dict[str, str]):
    """What the robot knows of each part from a look where they stand apart: its signature and
    its height, by the object at each cell."""
    from seeplan.perception.column_fit import Signature

    return ({by_cell[b.cell]: Signature.of(b) for b in p.objects},
            {by_cell[b.cell]: b.height for b in p.objects})


def _seen(text: str, task: dict | None = None, seed: int = 0):
    inst = parse_instance(text)
    spec = TaskSpec.model_validate(task or task_dict(inst.problem))
    return inst, spec, perceive(_cloud(inst, seed=seed), spec, inst.catalogue)


@pytest.mark.parametrize("text", [STACK2, STACK3, UNNAMED, END_TO_END], ids=["stack2", "stack3", "unnamed", "ends"])
def test_the_first_look_sees_each_object_of_a_column_in_order(text):
    inst, spec, p = _seen(text)
    assert not p.ambiguous, p.ambiguous
    seen = to_problem(p, spec, inst.name, inst.catalogue).init
    truth = inst.problem.init
    assert {o: (seen.is_at[o], seen.ori_is[o]) for o in seen.objects} == \
        {o: (truth.is_at[o], truth.ori_is[o]) for o in truth.objects}


def test_a_task_file_says_which_object_rests_on_which():
    inst = parse_instance(STACK2)
    task = task_dict(inst.problem)
    assert task["objects"]["obj2"] == {"near": "loc_1x1", "on": "obj1"}
    del task["objects"]["obj2"]["on"]  # two task objects near one cell, their order left unsaid
    with pytest.raises(PerceptionError, match=r"loc_1x1: the task names obj1, obj2 near it.*\(on:\)"):
        _seen(STACK2, task)


@pytest.mark.parametrize("objects, says", [
    ({"a": {"near": "loc_0x0", "on": "b"}}, "not an object of the task"),
    ({"a": {"near": "loc_0x0", "on": "b"}, "b": {"near": "loc_1x0"}}, "near loc_1x0"),
    ({"a": {"near": "loc_0x0", "on": "b"}, "b": {"near": "loc_0x0", "on": "a"}}, "cycle"),
    ({"a": {"near": "loc_0x0", "on": "c"}, "b": {"near": "loc_0x0", "on": "c"}, "c": {"near": "loc_0x0"}},
     "two objects rest on c"),
])
def test_bad_stacks_in_a_task_file_are_refused(objects, says):
    with pytest.raises(ValueError, match=says):
        TaskSpec.model_validate({"objects": objects})


ALIKE_END_TO_END = """
name: alike
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: SHAPE, at: loc_2x0, orientation: horiz_y}
  sco1: {shape: SHAPE, at: loc_2x1, orientation: horiz_y}
  sco2: {shape: nut_m30, at: loc_0x2, orientation: vert}
goal:
  - below: [loc_4x0, obj1]
max_steps: 3
"""


def test_tracking_keeps_two_alike_parts_lying_end_to_end_at_their_cells():
    """Two parts alike, touching end to end, are seen as one blob; tracking cuts it, and each
    piece keeps the cell of the object it was (a swap, or both on one cell, put one a cell away)."""
    from seeplan.perception.column_fit import Signature
    from seeplan.perception.track import track

    inst = parse_instance(ALIKE_END_TO_END.replace("SHAPE", "aluprofil_s40_100_gray"))
    truth = inst.problem.init
    by_cell = {truth.is_at[o]: o for o in truth.objects}

    apart = next(p for p in (_look(inst, seed=k) for k in range(50, 60)) if len(p.objects) == 3)  # the signatures, each part alone
    signatures = {by_cell[b.cell]: Signature.of(b) for b in apart.objects}
    heights = {(by_cell[b.cell], b.orientation): b.height for b in apart.objects}
    merged = 0
    for seed in range(8):
        p = _look(inst, seed=seed)
        merged += len(p.objects) == 2
        seen = track(p, truth, signatures, lambda o, r: heights.get((o, r)))
        assert seen.state == truth, (seed, seen.notes)
    assert merged >= 2  # the case under test happened


NUT_ON_PROFILE = """
name: nut_on_profile
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_s40_100_gray, at: loc_2x1, orientation: horiz_x}
  obj2: {shape: nut_m30, at: obj1, orientation: vert}
goal:
  - below: [loc_4x0, obj1]
max_steps: 3
"""


@pytest.mark.parametrize("top_mm, resized", [(None, []), (100, ["obj2"])], ids=["as-believed", "wrong-shape"])
def test_a_column_top_at_another_height_than_its_shape_is_seen_and_put_in_doubt(top_mm, resized):
    """A nut lies on a profile.  Believed with its true height, the column is explained as it is;
    believed 100 mm high (a wrong recognition: a standing bolt), the column is still explained,
    the nut seen where it is, and its shape put in doubt, never lost."""
    from seeplan.perception.track import track

    inst = parse_instance(NUT_ON_PROFILE)
    truth = inst.problem.init
    p = _look(inst, seed=3)
    assert len(p.objects) == 1  # one column
    apart = truth.moved("obj2", "loc_0x2", truth.ori_is["obj2"])
    alone = _look(inst, apart, seed=4)
    signatures, heights = _known(alone, {"loc_2x1": "obj1", "loc_0x2": "obj2"})
    heights_true = dict(heights)
    if top_mm is not None:
        heights["obj2"] = top_mm / 1000
    seen = track(p, truth, signatures, lambda o, r: heights[o])
    assert seen.state == truth, seen.notes
    assert list(seen.resized) == resized, seen.notes
    for o, h in seen.resized.items():  # the height seen: the nut's thickness, not the bolt's 100 mm
        assert abs(h - heights_true[o]) < 0.01, (h, heights_true[o])



@pytest.mark.parametrize("believed_mm, resized", [(None, []), (100, ["obj1"])], ids=["as-believed", "wrong-shape"])
def test_a_lone_part_at_another_height_than_its_shape_is_put_in_doubt(believed_mm, resized):
    """A profile lies alone.  Believed 100 mm high (a wrong recognition: a standing part), it is
    still seen where it is, and its shape is put in doubt with the height seen, so the next
    stack on it is explained by what is there."""
    from seeplan.perception.track import track

    inst = parse_instance(NUT_ON_PROFILE)
    truth = inst.problem.init
    apart = truth.moved("obj2", "loc_0x2", truth.ori_is["obj2"])
    p = _look(inst, apart, seed=4)
    signatures, heights = _known(p, {"loc_2x1": "obj1", "loc_0x2": "obj2"})
    true_h = heights["obj1"]
    if believed_mm is not None:
        heights["obj1"] = believed_mm / 1000
    seen = track(_look(inst, apart, seed=5), apart, signatures, lambda o, r: heights[o])
    assert seen.state == apart, seen.notes
    assert list(seen.resized) == resized, seen.notes
    for h in seen.resized.values():  # the profile's 40 mm, not the 100 believed
        assert abs(h - true_h) < 0.01, (h, true_h)



BESIDE_TOWER = """
name: beside_tower
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_s40_100_gray, at: loc_2x1, orientation: horiz_x}
  obj2: {shape: nut_m30, at: obj1, orientation: vert}
  sco1: {shape: bolt_m20_100, at: loc_1x1, orientation: horiz_x}
goal:
  - below: [loc_4x0, obj1]
max_steps: 3
"""


def test_a_part_touching_a_tower_from_the_next_cell_is_seen_not_swallowed():
    """A bolt lies end to end against a tower from the next cell, so perception gives one blob
    longer than any part.  The tower is explained by its part of the blob and the bolt by the
    rest: seen where it is, not kept where it was believed."""
    from seeplan.perception.track import track

    inst = parse_instance(BESIDE_TOWER)
    truth = inst.problem.init
    apart = truth.moved("obj2", "loc_0x2", truth.ori_is["obj2"]).moved("sco1", "loc_4x2", truth.ori_is["sco1"])
    alone = _look(inst, apart, seed=4)
    signatures, heights = _known(alone, {"loc_2x1": "obj1", "loc_0x2": "obj2", "loc_4x2": "sco1"})
    p = _look(inst, seed=3)
    assert len(p.objects) == 1  # the bolt and the tower touch
    seen = track(p, truth, signatures, lambda o, r: heights[o])
    assert seen.state == truth, seen.notes
    assert not any("not seen" in n for n in seen.notes), seen.notes
    assert {b.name for b in seen.perception.objects} == {"obj1", "obj2", "sco1"}

TOWER3 = """
name: tower3
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_s40_100_gray, at: loc_2x1, orientation: horiz_x}
  obj2: {shape: aluprofil_s40_100_black, at: obj1, orientation: horiz_y}
  obj3: {shape: bolt_m20_100, at: obj2, orientation: vert}
goal:
  - below: [loc_2x1, obj1]
  - below: [obj1, obj2]
  - below: [obj2, obj3]
max_steps: 3
"""


@pytest.mark.parametrize("off_mm, says", [(20, None), (70, "obj3: the column under it leans (70 mm off its foot)")])
def test_a_goal_tower_seen_leaning_is_not_verified(off_mm, says):
    """The goal's tower is seen, but its top's part is centred ``off_mm`` from its foot's: upright
    (within the 30 mm that upright towers show), it is verified; leaning, its top is named."""
    from types import SimpleNamespace

    from seeplan.endtoend.verify import verify
    from seeplan.perception.localize import Blob
    from seeplan.perception.track import Seen

    inst = parse_instance(TOWER3)
    state = inst.problem.init

    def part(name, x):
        return Blob(np.arange(1), np.array([0.24 + x, 0.12, 0.05]), 0.1, np.array([1.0, 0.0]), (0.1, 0.04),
                    np.ones(3), cell="loc_2x1", name=name)

    seen = Seen(state, SimpleNamespace(objects=[part("obj1", 0.0), part("obj2", off_mm / 2000),
                                                part("obj3", off_mm / 1000)]))  # type: ignore[arg-type]
    assert verify(lambda s: seen, {}, inst.problem, seen) == says


@pytest.mark.parametrize("case", ["top-unknown", "top-wrong", "middle-wrong"])
def test_a_tower_seen_whole_at_heights_its_shapes_do_not_give_is_kept_as_believed(case):
    """A tower of three is seen as one part, at a height the heights believed do not give, and the
    bolt on top was first seen short (its extents 70 % of its own, part hidden).  Its top never
    recognised: the top's height is measured on the parts below.  Its top believed 40 mm (a
    wrong answer): the tower is kept, the top in doubt at the height left to it.  The middle
    profile believed standing (100 mm), the top's shape just asked again and trusted: the middle
    one is in doubt.  Verifying a goal, heights are never guessed: the wrong top leaves the
    tower unexplained."""
    from dataclasses import replace

    from seeplan.perception.track import track

    inst = parse_instance(TOWER3)
    truth = inst.problem.init
    p = _look(inst, seed=3)
    assert len(p.objects) == 1  # the tower is one part
    apart = truth.moved("obj2", "loc_0x2", truth.ori_is["obj2"]).moved("obj3", "loc_4x0", truth.ori_is["obj3"])
    signatures, heights = _known(_look(inst, apart, seed=4), {"loc_2x1": "obj1", "loc_0x2": "obj2", "loc_4x0": "obj3"})
    signatures["obj3"] = replace(signatures["obj3"], dims=tuple(0.7 * d for d in signatures["obj3"].dims))
    true_h = {o: inst.shapes[o].height(truth.ori_is[o]) / 1000 for o in truth.objects}
    believed = {"top-unknown": {**true_h, "obj3": None}, "top-wrong": {**true_h, "obj3": 0.04},
                "middle-wrong": {**true_h, "obj2": 0.1}}[case]
    trusted = frozenset({"obj3"} if case == "middle-wrong" else ())
    seen = track(p, truth, signatures, lambda o, r: believed[o], trusted=trusted)
    assert seen.state == truth, seen.notes
    doubted = {"top-unknown": [], "top-wrong": ["obj3"], "middle-wrong": ["obj2"]}[case]
    assert list(seen.resized) == doubted and seen.guessed == doubted, seen.notes
    for o, h in {**seen.resized, **seen.measured}.items():  # the height left to it: its own
        assert abs(h - true_h[o]) < 0.015, (o, h, true_h[o])
    strict = track(p, truth, signatures, lambda o, r: believed[o], strict=True, trusted=trusted)
    assert (strict.state == truth) == (case == "top-unknown"), strict.notes
    assert not strict.guessed


def test_a_goal_top_fallen_beside_a_part_that_bears_others_is_not_verified():
    """Study episode 32: a goal tower's top fell, and lies in a cell another part holds.  The strict
    look leaves its part unexplained.  That part is likest the tower's foot, but the foot bears
    the tower, so it is where believed; it is like the top too, which nothing rests on: the goal
    is not verified, and the look is tracked with the top beside it, at the nearest free cell."""
    from types import SimpleNamespace

    from seeplan.endtoend.verify import verify
    from seeplan.perception.column_fit import Signature
    from seeplan.perception.localize import Blob
    from seeplan.perception.track import Seen

    inst = parse_instance(TOWER3)
    state = inst.problem.init
    grey = np.array([0.5, 0.5, 0.5])
    fallen = Blob(np.arange(1), np.array([0.3, 0.1, 0.01]), 0.03, np.array([1.0, 0.0]), (0.11, 0.03), grey,
                  cell="loc_2x1", orientation=Orientation.HORIZ_X)
    signatures = {"obj1": Signature((0.5, 0.5, 0.5), (0.1, 0.04, 0.03)), "obj2": Signature((0.1, 0.1, 0.1), (0.1, 0.04, 0.04)),
                  "obj3": Signature((0.5, 0.5, 0.5), (0.1125, 0.03, 0.02))}
    assert signatures["obj1"].cost(fallen) < signatures["obj3"].cost(fallen) < 2  # likest the foot, like the top
    rechecked = []

    def recheck(belief):
        rechecked.append(belief)
        return Seen(belief, SimpleNamespace(objects=[]), extra=[] if rechecked[1:] else [fallen])  # type: ignore[arg-type]

    out = verify(recheck, signatures, inst.problem, Seen(state, SimpleNamespace(objects=[])))  # type: ignore[arg-type]
    assert isinstance(out, Seen) and out.state is not None
    assert out.state.is_at["obj3"] != "obj2" and out.state.is_at["obj3"] not in state.is_at.values()
    assert out.state.ori_is["obj3"] is Orientation.HORIZ_X


FAR_NUT = """
name: far_nut
grid: {rows: 8, cols: 6}
objects:
  obj1: {shape: nut_m20, at: loc_7x5, orientation: vert}
  sco1: {shape: bolt_m20_100, at: loc_1x1, orientation: vert}
  sco2: {shape: nut_m20, at: loc_7x2, orientation: vert}
goal:
  - below: [loc_0x0, obj1]
max_steps: 3
"""


def test_a_flat_nut_at_the_far_corner_is_seen_though_by_few_points():
    """At the far corner of an 8x6 grid a flat nut shows 20-50 points, sometimes in two clusters,
    fewer than a part alone needs; taken together on a cell no part occupies, it is seen."""
    inst = parse_instance(FAR_NUT)
    for seed in range(6):
        p = _look(inst, seed=seed)
        assert sorted(b.cell for b in p.objects) == ["loc_1x1", "loc_7x2", "loc_7x5"], seed


def _end_to_end(first_top: float, second_top: float, gap: tuple[float, float], rng) -> np.ndarray:
    """Points of two parts' tops along t (metres), the first below ``gap[0]``, the second above
    ``gap[1]``, with the first's end face seen (points from the table to its top at ``gap[0]``)."""
    t1, t2 = rng.uniform(-0.1, gap[0], 400), rng.uniform(gap[1], 0.1, 400)
    face = np.column_stack([np.full(40, gap[0]), np.zeros(40), rng.uniform(0.008, first_top, 40)])
    tops = [np.column_stack([t, np.zeros_like(t), h + rng.normal(0, 0.001, len(t))])
            for t, h in ((t1, first_top), (t2, second_top))]
    return np.vstack([*tops, face])


@pytest.mark.parametrize("first_top, second_top, gap, meets", [
    (0.040, 0.020, (0.009, 0.009), 0.009),  # a high part's end 9 mm past the border: where the top steps
    (0.020, 0.020, (0.010, 0.016), 0.013),  # parts as high: the gap between them
    (0.020, 0.020, (0.0, 0.0), 0.0),  # no step, no gap: the border
], ids=["step", "gap", "flat"])
def test_two_parts_end_to_end_are_cut_where_they_meet_not_at_the_border(first_top, second_top, gap, meets):
    """Episode 127 of the loop study: a profile 40 mm high lay across its cell's border, end to end
    with a 20 mm one, which took its end, was seen 40 mm high and recognised as a bolt; the plan
    that followed took INT past the episode's time."""
    from seeplan.perception.meeting import meeting

    pts = _end_to_end(first_top, second_top, gap, np.random.default_rng(0))
    assert abs(meeting(pts[:, 0], pts[:, 2]) - meets) <= 0.003


TOWER_OF_FIVE = """
name: tower_of_five
grid: {rows: 8, cols: 6}
objects:
  obj1: {shape: aluprofil_f20_100_black, at: loc_7x1, orientation: vert}
  obj2: {shape: aluprofil_f20_100_gray, at: obj1, orientation: vert}
  obj3: {shape: aluprofil_f20_100_black, at: obj2, orientation: vert}
  obj4: {shape: aluprofil_f20_100_gray, at: obj3, orientation: vert}
  obj5: {shape: aluprofil_f20_100_black, at: obj4, orientation: vert}
goal:
  - below: [loc_0x2, obj1]
max_steps: 3
"""
TOWER_BEFORE_COLUMN = """
name: tower_before_column
grid: {rows: 5, cols: 3}
objects:
  sco1: {shape: aluprofil_s40_100_black, at: loc_1x0, orientation: vert}
  sco2: {shape: aluprofil_s40_100_gray, at: sco1, orientation: vert}
  sco3: {shape: aluprofil_s40_100_black, at: sco2, orientation: vert}
  obj1: {shape: aluprofil_f20_100_gray, at: loc_3x1, orientation: horiz_x}
  obj2: {shape: nut_m30, at: obj1, orientation: vert}
goal:
  - below: [loc_0x2, obj1]
max_steps: 3
"""


def test_a_tower_of_five_is_seen_to_its_top_and_what_a_tower_hides_from_the_other_side():
    """Episode 161 of the loop study: a tower of five standing profiles, 0.5 m, lost its top to the
    work volume's old 0.4 m.  Episode 152: a column behind a taller one, on the camera's line of
    sight, is hidden from the robot's side (here a nut on a profile behind a tower of three) and
    seen from the grid's other side (``Camera.opposite``)."""
    from seeplan.scenes.camera import Camera

    def heights(inst, camera=None):
        frame, cam, _ = render_state(inst, seed=1, camera=camera)
        p = perceive(cloud_of_frame(frame.color, frame.depth_mm, cam, inst.problem.grid, inst.name))
        return {b.cell: b.height for b in p.objects}

    five = heights(parse_instance(TOWER_OF_FIVE))
    assert abs(five["loc_7x1"] - 0.5) < 0.02, five
    inst = parse_instance(TOWER_BEFORE_COLUMN)
    mine, other = heights(inst), heights(inst, Camera.opposite(inst.problem.grid))
    assert "loc_3x1" not in mine and abs(other["loc_3x1"] - 0.049) < 0.01, (mine, other)


PROFILE_BEHIND_TOWER = """
name: profile_behind_tower
grid: {rows: 5, cols: 3}
objects:
  sco1: {shape: aluprofil_s40_100_black, at: loc_1x0, orientation: vert}
  sco2: {shape: aluprofil_s40_100_gray, at: loc_0x2, orientation: horiz_x}
  sco3: {shape: aluprofil_s40_100_black, at: loc_4x0, orientation: horiz_y}
  obj1: {shape: aluprofil_f20_100_black, at: loc_3x1, orientation: horiz_y}
  obj2: {shape: tube_r20, at: loc_4x2, orientation: horiz_x}
goal:
  - below: [loc_0x0, obj1]
max_steps: 3
"""


@pytest.mark.parametrize("tower", [True, False], ids=["behind-a-tower", "in-the-open"])
def test_a_part_seen_only_in_part_where_it_was_is_that_part(tower):
    """Episode 71: a profile lying behind a tower showed a few points of its end, more like a tube
    hidden one cell away than like the profile's whole; the tube took them and the profile was
    lost.  A piece where an object was, of its colour and no larger, with a taller part hiding the
    rest of its cell, is that object in its believed orientation, and the tube, unseen, stays where
    it was.  With nothing in front to hide the rest, a piece is only what its likeness says."""
    from seeplan.perception.column_fit import Signature
    from seeplan.perception.track import track

    inst = parse_instance(PROFILE_BEHIND_TOWER)
    low = inst.problem.init  # the tower one part high: every part seen whole
    built = low.moved("sco2", "sco1", Orientation.VERT).moved("sco3", "sco2", Orientation.VERT)
    by_cell = {low.is_at[o]: o for o in low.objects}
    signatures = {by_cell[b.cell]: Signature.of(b) for b in _look(inst, low, seed=1).objects}
    p = _look(inst, built, seed=1)
    piece = next(b for b in p.objects if b.cell == "loc_3x1")
    assert piece.points < 150 and max(piece.extents) < 0.04  # the profile's end, the rest hidden
    assert signatures["obj1"].cost(piece) > signatures["obj2"].cost(piece)  # like the tube, as a whole
    p.objects = [b for b in p.objects if b.cell != "loc_4x2" and (tower or b.cell != "loc_1x0")]  # the tube hidden too
    seen = track(p, built, signatures, lambda o, r: inst.shapes[o].height(r) / 1000)
    if tower:
        assert seen.pieces == ["obj1"] and seen.state is not None, seen.notes
        assert seen.state.is_at["obj1"] == "loc_3x1" and seen.state.ori_is["obj1"] is Orientation.HORIZ_Y
        assert any("obj2: not seen" in n for n in seen.notes), seen.notes
    else:
        assert not seen.pieces and (seen.state is None or seen.state.is_at["obj2"] == "loc_3x1"), seen.notes


def test_a_column_top_of_unknown_height_is_measured_on_what_is_below():
    """Episode 152: a bolt placed standing on a tower (its standing height not known) was seen
    without that height being kept, and the next part placed on it made a column no belief
    explained.  The top's height is the column's less the parts' below."""
    from seeplan.perception.track import track

    inst = parse_instance(NUT_ON_PROFILE)
    truth = inst.problem.init
    apart = _look(inst, truth.moved("obj2", "loc_0x2", truth.ori_is["obj2"]), seed=4)
    signatures, heights = _known(apart, {"loc_2x1": "obj1", "loc_0x2": "obj2"})
    seen = track(_look(inst, seed=3), truth, signatures, lambda o, r: heights[o] if o == "obj1" else None)
    assert seen.state == truth and not seen.resized, seen.notes
    assert abs(seen.measured["obj2"] - heights["obj2"]) < 0.01, (seen.measured, heights)


CROSSWISE = """
name: crosswise
grid: {rows: 8, cols: 6}
objects:
  obj1: {shape: aluprofil_f20_100_gray, at: AT1, orientation: horiz_x}
  obj2: {shape: aluprofil_f20_100_gray, at: AT2, orientation: horiz_y}
  obj3: {shape: aluprofil_s40_100_gray, at: AT3, orientation: vert}
  sco1: {shape: bolt_m20_100, at: loc_5x3, orientation: vert}
goal:
  - below: [loc_4x0, obj1]
max_steps: 3
"""


def test_a_part_lying_across_the_one_below_leaves_no_unexplained_part():
    """Loop study episode 82: a profile laid across another, a standing one on top.  From the
    camera's side the lower profile's far end shows apart, low and small, and the middle one's
    overhanging ends float with nothing seen under them; each is that layer's end, not a part of
    its own (the last resort gave such a part to another tower's top, and the episode spent its
    move budget)."""
    from seeplan.perception.column_fit import Signature
    from seeplan.perception.track import track

    apart = parse_instance(CROSSWISE.replace("AT1", "loc_0x1").replace("AT2", "loc_3x1").replace("AT3", "loc_6x1"))
    p = _look(apart)
    by_cell = {apart.problem.init.is_at[o]: o for o in apart.problem.init.objects}
    signatures = {by_cell[b.cell]: Signature.of(b) for b in p.objects}
    heights = {(by_cell[b.cell], b.orientation): b.height for b in p.objects}
    inst = parse_instance(CROSSWISE.replace("AT1", "loc_0x1").replace("AT2", "obj1").replace("AT3", "obj2"))
    truth, ends = inst.problem.init, 0
    for seed in (2, 3):  # the lower end seen apart, the overhanging ends floating: both
        seen = track(_look(inst, seed=seed), truth, signatures, lambda o, r: heights.get((o, r)))
        assert seen.state == truth and not seen.extra, (seed, seen.notes)
        ends += sum("an end seen apart at loc_0x1" in n for n in seen.notes)
    assert ends >= 3  # the case under test happened: without its handling, each was an unexplained part


def test_a_part_hidden_in_a_columns_middle_is_kept_under_the_part_seen_above_it():
    """Loop study episode 12 (two towers, middle faults): the top of a column of three is seen
    straight on the bottom part, the middle one not told apart.  The middle one is kept between
    them, as the bottom one is kept under a part seen where it was (it was lost: `cannot tell apart`)."""
    from seeplan.perception.track import _last_resort
    from seeplan.world.state import State

    belief = State.of({"a": "loc_1x2", "b": "a", "t": "b", "s": "loc_3x0"},
                      {"a": Orientation.HORIZ_X, "b": Orientation.HORIZ_X, "t": Orientation.VERT, "s": Orientation.VERT})
    for seen_at in ({"a": "loc_1x2", "t": "a", "s": "loc_3x0"}, {"t": "loc_1x2", "s": "loc_3x0"}):
        at, notes = dict(seen_at), []
        _last_resort(belief, {}, at, {}, {}, [], [], notes, lambda o, r: None, None)  # type: ignore[arg-type]
        assert State.of(at, belief.ori_is) == belief, (seen_at, notes)
        assert all("kept under" in n for n in notes) and len(notes) == 3 - len(seen_at) + 1, notes


T_SHAPE = """
name: tee
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_f20_100_black, at: loc_2x1, orientation: horiz_x}
  sco1: {shape: aluprofil_f20_100_gray, at: loc_3x1, orientation: horiz_y}
goal:
  - below: [loc_4x0, obj1]
max_steps: 3
"""


@pytest.mark.parametrize("yaw", [0.0, 20.0])
def test_two_parts_touching_in_a_t_are_told_apart(yaw):
    """A profile fallen with its end against another's side (a T) is seen as one blob, which
    k-means in two cuts across both parts.  Tracking regroups the blob's points and sees both,
    the part lying where it was believed as long as its shape; before, one of them was lost."""
    from seeplan.perception.track import track
    from seeplan.scenes.camera import Camera
    from seeplan.scenes.placement import object_pose, placement_at
    from seeplan.scenes.render import render
    from seeplan.scenes.sensor import SensorModel

    inst = parse_instance(T_SHAPE)
    grid, shapes, truth = inst.problem.grid, inst.shapes, inst.problem.init
    signatures, heights = _known(_look(inst, seed=1), {"loc_2x1": "obj1", "loc_3x1": "sco1"})
    centre = np.array(grid.centre(grid.cell("loc_2x1")))
    placed = [placement_at(grid, "obj1", shapes["obj1"], object_pose(shapes["obj1"], Orientation.HORIZ_X, centre, 0.0, 0.0)),
              placement_at(grid, "sco1", shapes["sco1"], object_pose(shapes["sco1"], Orientation.HORIZ_Y,
                                                                     centre + [0.0, 0.061], 0.0, yaw))]
    camera = Camera.default(grid)
    frame = render(grid, placed, camera, SensorModel(), 0)
    p = perceive(cloud_of_frame(frame.color, frame.depth_mm, camera, grid, inst.name))
    assert len(p.objects) == 1  # the case under test: the two touch
    seen = track(p, truth.moved("sco1", "loc_0x0", Orientation.HORIZ_Y), signatures, lambda o, r: heights[o])
    assert seen.state is not None and not seen.lost, seen.notes
    assert seen.state.is_at["obj1"] == "loc_2x1"
    obj1 = next(b for b in seen.perception.objects if b.name == "obj1")
    assert 0.09 < obj1.extents[0] < 0.11 and obj1.extents[1] < 0.03, obj1.extents
