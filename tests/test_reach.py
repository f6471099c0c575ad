"""The hand, its reach in MuJoCo, and the reach relation's file."""

from __future__ import annotations

import json

import numpy as np
import pytest

from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.hand import grasp, packaged_hand
from seeplan.world.reach import (
    LEVELS,
    SIDES,
    ReachError,
    level_of,
    leveled,
    load_reach,
    parse_reach,
    side_name,
    swap,
)
from seeplan.world.shapes import Orientation

V, X, Y = Orientation.VERT, Orientation.HORIZ_X, Orientation.HORIZ_Y


def test_every_grasp_fits_the_hand_and_keeps_its_fingertips_off_the_support():
    cat, hand = packaged_catalogue(), packaged_hand()
    for name in cat.names:
        for r in Orientation:
            g = grasp(hand, cat.shape(name), r)
            assert g.across_mm + 2 * hand.opening_margin_mm <= hand.max_opening_mm, g
            assert g.height_mm - hand.finger_mm[0] / 2 >= hand.tip_clearance_mm, g


def test_a_standing_bolt_in_front_blocks_the_reach_to_a_nut_and_a_lying_one_does_not():
    pytest.importorskip("mujoco")
    from seeplan.physics.reach import Parameters, trial

    cat, hand = packaged_catalogue(), packaged_hand()
    bolt, nut = cat.shape("bolt_m20_100"), cat.shape("nut_m20")
    rng, p = np.random.default_rng(7), Parameters(trials=1)
    standing = [trial(hand, nut, V, bolt, V, "front", rng, p) for _ in range(2)]
    lying = [trial(hand, nut, V, bolt, X, "front", rng, p) for _ in range(2)]
    assert all(hit and names == ["neighbour"] for hit, _, names in standing), standing
    assert not any(hit for hit, _, _ in lying), lying
    raised = [trial(hand, nut, V, bolt, X, "front", rng, p, (100.0, 100.0)) for _ in range(2)]  # on a standing part
    assert all(hit and names == ["neighbour"] for hit, _, names in raised), raised


@pytest.mark.parametrize(("under", "level"), [
    ((), 0), (((V,),), 2), (((X,),), 1), (((X,), (Y,)), 3), (((V,), (X,)), 4), (((X,), (X,), (X,)), 4)])
def test_a_parts_level_comes_from_the_orientations_under_it(under, level):
    """(the parts under the top one, from the bottom up, by orientation)"""
    names = [f"p{k}" for k in range(len(under) + 1)]
    is_at = {n: (names[k - 1] if k else "loc_0x0") for k, n in enumerate(names)}
    ori_is = {n: (under[k][0] if k < len(under) else V) for k, n in enumerate(names)}
    assert level_of(is_at, ori_is, names[-1]) == level and LEVELS[level]


def test_a_raised_lying_part_in_front_blocks_a_reach_that_one_on_the_table_does_not():
    """Under a relation that measured levels, a neighbour is checked at its level alone, in the
    world's checks, the planner's (every strategy, PDDL's in test_peers) and the bound's."""
    from conftest import raised_instance
    from seeplan.endtoend.instance import plan_instance
    from seeplan.planning.validate import validate_plan
    from seeplan.strategies import Options
    from seeplan.world.checks import move_checks, truth
    from seeplan.world.lower_bound import lower_bound
    from seeplan.world.task import Move

    for raised, moves in ((True, 2), (False, 1)):
        inst = raised_instance(raised)
        p = inst.problem
        fails = truth(inst.shapes.__getitem__, p.thresholds)
        checks = [c for c in move_checks(p.grid, p.init, Move("nut", "loc_0x0", V), model=p.check_model)
                  if c.blocker == "bolt"]
        assert [(c.side, fails(c.basis)) for c in checks] == [("front_l2", True) if raised else ("front", False)]
        assert lower_bound(p, lambda b, f=fails: f(b) is True) == moves
        for name in ("pre", "int", "filt", "repl"):
            r = plan_instance(inst, name, Options())
            assert len(r.plans[0].plan) == moves and validate_plan(p, r.plans[0].plan, inst.shapes), name


def _file(cat, **change) -> dict:
    rows = [{"neighbour": a, "neighbour_orientation": ra.value, "target": b, "target_orientation": rb.value,
             "side": s, "trials": 2, "touched": 0, "clear": True}
            for a in cat.names for ra in Orientation for b in cat.names for rb in Orientation for s in SIDES]
    data = {"format": 2, "catalogue": {"name": cat.name, "content_hash": cat.content_hash}, "hand": {},
            "parameters": {"trials": 2, "min_share": 0.95}, "reaches": rows}
    return {**data, **change}


def test_a_whole_reach_file_reads_and_a_broken_one_is_one_line(tmp_path):
    cat = packaged_catalogue()
    good = parse_reach(json.dumps(_file(cat)), "reach.json", cat)
    assert not good.blocks("bolt_m20_100", V, "nut_m20", V) and good.sides == ()
    text = json.dumps(_file(cat))
    bad = {"truncated": text[: len(text) // 2],
           "mismatched": json.dumps(_file(cat, catalogue={"name": "other", "content_hash": "0" * 16})),
           "short": json.dumps(_file(cat, reaches=_file(cat)["reaches"][:-1])),
           "lying": json.dumps(_file(cat, reaches=[{**r, "touched": 2} for r in _file(cat)["reaches"]])),
           "format 1": json.dumps(_file(cat, format=1)),
           "level beyond": json.dumps(_file(cat, format=3, reaches=[*_file(cat)["reaches"], {**_file(cat)["reaches"][0],
                                                                                          "level": len(LEVELS)}])),
           "unsimulated touch": json.dumps(_file(cat, reaches=[{**r, "touched": 1, "clear": False, "simulated": False}
                                                               for r in _file(cat)["reaches"]]))}
    for what, body in bad.items():
        path = tmp_path / f"{what}.json"
        path.write_text(body)
        with pytest.raises(ReachError) as e:
            load_reach(path, cat)
        assert "\n" not in str(e.value) and str(path) in str(e.value), what
    with pytest.raises(ReachError, match="larger than"):
        load_reach("/dev/zero", cat)


def _blocked(bolt: str, nut_at: str = "loc_4x0", bolt_at: str = "loc_3x0"):
    from seeplan.world.loader import parse_instance

    return parse_instance(f"""name: blocked
grid: {{rows: 5, cols: 3}}
objects:
  nut: {{shape: nut_m20, at: {nut_at}, orientation: vert}}
  bolt: {{shape: bolt_m20_100, at: {bolt_at}, orientation: {bolt}}}
goal:
  - below: [loc_4x2, nut]
max_steps: 2
""")


@pytest.mark.parametrize(("nut_at", "bolt_at"), [
    ("loc_4x0", "loc_3x0"),  # the approach along the rows
    ("loc_0x1", "loc_0x0"),  # along the front row from the shoulder's side (the paper's instance 1)
    ("loc_1x1", "loc_0x0"),  # diagonal
])
def test_a_plan_through_a_blocked_approach_reports_the_collision_with_the_neighbour_by_name(nut_at, bolt_at):
    pytest.importorskip("mujoco")
    from seeplan.physics.replay import replay
    from seeplan.world.reach import near_cell, packaged_reach
    from seeplan.world.task import Move, Plan

    inst = _blocked("vert", nut_at, bolt_at)
    side = next(s for s in packaged_reach(packaged_catalogue()).sides if near_cell(inst.problem.grid, nut_at, s))
    assert near_cell(inst.problem.grid, nut_at, side) == bolt_at and side.split("_turned")[0].endswith("front")
    plan = Plan((Move("nut", "loc_4x2", V),))
    hit = replay(inst, plan, hand=packaged_hand())
    assert [(c["t"], c["touched"], c["phase"]) for c in hit.collisions] == [(0, "bolt", "pick")]
    assert hit.collisions[0]["moved_mm"] > (1 if nut_at == "loc_4x0" else 0)  # diagonally, a graze
    assert replay(_blocked("horiz_x", nut_at, bolt_at), plan, hand=packaged_hand()).collisions == []


PAPER_AND_RANDOM = ["instance1", "instance2", "instance3", *(f"random{s}" for s in range(8))]


@pytest.mark.parametrize("name", PAPER_AND_RANDOM)
def test_no_strategy_gives_a_plan_that_collides_under_the_measured_reach(name):
    pytest.importorskip("mujoco")
    from seeplan.api import plan
    from seeplan.physics.replay import replay
    from seeplan.world.loader import load_instance
    from seeplan.world.random_instances import random_task_instance
    from seeplan.world.task import Instance

    inst = load_instance(name) if name.startswith("instance") else random_task_instance(70 + int(name[6:]))
    plans = {}
    for strategy in ("pre", "int", "filt", "repl"):
        r = plan(inst, strategy, reach="physics", timeout=60)
        assert r.result.reach["name"] == "physics", strategy
        if r.result.plans:
            plans.setdefault(r.result.plans[0].plan, []).append(strategy)
    under = r.problem  # the problem as planned (its reach relation included)
    for p, by in plans.items():
        hit = replay(Instance(under, inst.shapes), p, hand=packaged_hand())
        assert hit.collisions == [], (by, str(p), hit.collisions)


def test_the_shipped_relation_says_a_standing_bolt_in_front_blocks_a_nut_and_a_lying_one_does_not():
    from seeplan.world.reach import packaged_reach

    rel = packaged_reach(packaged_catalogue())
    assert rel is not None and rel.name == "physics" and "front" in rel.sides and "front_turned" in rel.sides
    for r_nut in Orientation:
        assert rel.blocks("bolt_m20_100", V, "nut_m20", r_nut)
        assert not rel.blocks("bolt_m20_100", X, "nut_m20", r_nut)
        assert not rel.blocks("bolt_m20_100", V, "nut_m20", r_nut, "left")
        assert rel.blocks("bolt_m20_100", V, "nut_m20", r_nut, "diagonal_front")
    assert rel.levels == len(LEVELS)  # raised neighbours: a lying bolt on a standing part in front blocks too
    assert rel.blocks("bolt_m20_100", X, "nut_m20", V, "front_l2") and not rel.blocks("bolt_m20_100", X, "nut_m20", V)
    assert not rel.blocks("bolt_m20_100", X, "nut_m20", V, "left_l2")
    for side in rel.sides:  # a quarter turn swaps the lying orientations: the relation as measured
        base, level = leveled(side)
        base = base.removesuffix("_turned")
        for r_n, r_t in [(X, Y), (Y, X), (X, V), (V, Y)]:
            assert rel.blocks("aluprofil_s40_100_gray", r_n, "bolt_m20_100", r_t, side_name(base + "_turned", level)) == \
                rel.blocks("aluprofil_s40_100_gray", swap(r_n), "bolt_m20_100", swap(r_t), side_name(base, level))


@pytest.mark.parametrize(("cell", "side", "near"), [
    ("loc_3x1", "front", "loc_2x1"), ("loc_3x1", "left", "loc_3x2"), ("loc_3x1", "front_right", "loc_2x0"),
    ("loc_0x1", "front_turned", "loc_0x0"), ("loc_0x1", "front", None), ("loc_0x1", "right_turned", "loc_1x1"),
    ("loc_1x1", "diagonal_front", "loc_0x0"), ("loc_1x1", "diagonal_front_left", "loc_0x1"),
    ("loc_1x1", "front", None), ("loc_0x0", "diagonal_front", None), ("loc_2x1", None, "loc_1x0"),
])
def test_the_neighbours_a_reach_meets_are_those_of_its_approach_from_the_shoulder(cell, side, near):
    from seeplan.world.grid import Grid
    from seeplan.world.reach import near_cell

    assert near_cell(Grid(), cell, side) == near


def _every_step(monkeypatch) -> None:
    """Trials step the world all along the path (no box clears the neighbour, the hand is near a part)."""
    import seeplan.physics.reach as rc

    monkeypatch.setattr(rc, "near_route", lambda boxes, route, part, margin: np.ones(len(route), dtype=bool))


def test_a_neighbour_beside_all_the_hand_sweeps_is_clear_unsimulated_and_simulated_it_is_untouched(monkeypatch):
    pytest.importorskip("mujoco")
    from seeplan.physics.reach import PARAMETERS, Parameters, _approach, _offset, measure, trial
    from seeplan.physics.sweep import lateral_gap_mm

    cat, hand, p = packaged_catalogue(), packaged_hand(), PARAMETERS
    bolt, nut = cat.shape("bolt_m20_100"), cat.shape("nut_m20")

    def gap(n, rn, t, rt, side):
        return lateral_gap_mm(hand, t, rt, n, rn, _offset(side, p.pitch_m), 45.0 * _approach(side),
                              p.offset_mm, p.yaw_deg)

    # the nearest the packaged catalogue comes to the margin: a lying bolt on the right of a nut
    assert p.skip_gap_mm < gap(bolt, Y, nut, X, "right") < p.skip_gap_mm + 5
    skipped = measure(bolt, Y, nut, X, "right", hand)
    assert not skipped.simulated and skipped.touched == 0 and skipped.max_moved_mm is None
    rng = np.random.default_rng(3)
    _every_step(monkeypatch)
    assert not any(trial(hand, nut, X, bolt, Y, "right", rng, Parameters(trials=1))[0] for _ in range(2))
    assert gap(bolt, V, nut, V, "front") < 0  # in front, the hand passes over it: simulated


def test_a_trial_no_box_of_the_hand_comes_near_touches_nothing_when_stepped(monkeypatch):
    """A lying tube raised in front of a standing profile: the trials whose tube stands clear of the
    boxes along the path (passed above) touch nothing when the world is stepped all along it, and
    the others are the trials stepped all along it."""
    pytest.importorskip("mujoco")
    from seeplan.physics.reach import PARAMETERS, level_ranges_mm, trial

    cat, hand = packaged_catalogue(), packaged_hand()
    tube, profile = cat.shape("tube_r20"), cat.shape("aluprofil_s40_100_gray")
    high = level_ranges_mm(cat)[4]
    boxed = [trial(hand, profile, V, tube, Y, "front", rng, PARAMETERS, high)
             for rng in [np.random.default_rng(11)] for _ in range(8)]
    _every_step(monkeypatch)
    stepped = [trial(hand, profile, V, tube, Y, "front", rng, PARAMETERS, high)
               for rng in [np.random.default_rng(11)] for _ in range(8)]
    cleared = [k for k, (hit, moved, names) in enumerate(boxed) if not hit and moved == 0.0 and names == []]
    assert cleared and len(cleared) < 8  # some trials pass above the boxes, some do not
    assert not any(stepped[k][0] for k in cleared)
    assert [b[0] for b in boxed] == [s[0] for s in stepped]


def test_the_quick_measurement_writes_its_pictures_and_no_relation(tmp_path):
    pytest.importorskip("mujoco")
    from typer.testing import CliRunner

    from seeplan.cli import app

    r = CliRunner().invoke(app, ["physics", "reach", "--quick", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "reach.png").stat().st_size > 5000 and (tmp_path / "reach-levels.png").stat().st_size > 5000
    assert "front:" in (tmp_path / "summary.txt").read_text() and not (tmp_path / "reach.json").exists()
