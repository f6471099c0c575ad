"""The hand, its reach in MuJoCo, and the reach relation's file."""

from __future__ import annotations

import json

import numpy as np
import pytest

from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.hand import grasp, packaged_hand
from seeplan.world.reach import SIDES, ReachError, load_reach, parse_reach
from seeplan.world.shapes import Orientation

V, X = Orientation.VERT, Orientation.HORIZ_X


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


def _file(cat, **change) -> dict:
    rows = [{"neighbour": a, "neighbour_orientation": ra.value, "target": b, "target_orientation": rb.value,
             "side": s, "trials": 2, "touched": 0, "clear": True}
            for a in cat.names for ra in Orientation for b in cat.names for rb in Orientation for s in SIDES]
    data = {"format": 1, "catalogue": {"name": cat.name, "content_hash": cat.content_hash}, "hand": {},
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
           "lying": json.dumps(_file(cat, reaches=[{**r, "touched": 2} for r in _file(cat)["reaches"]]))}
    for what, body in bad.items():
        path = tmp_path / f"{what}.json"
        path.write_text(body)
        with pytest.raises(ReachError) as e:
            load_reach(path, cat)
        assert "\n" not in str(e.value) and str(path) in str(e.value), what
    with pytest.raises(ReachError, match="larger than"):
        load_reach("/dev/zero", cat)


def _blocked(bolt: str):
    from seeplan.world.loader import parse_instance

    return parse_instance(f"""name: blocked
grid: {{rows: 5, cols: 3}}
objects:
  nut: {{shape: nut_m20, at: loc_4x0, orientation: vert}}
  bolt: {{shape: bolt_m20_100, at: loc_3x0, orientation: {bolt}}}
goal:
  - below: [loc_4x2, nut]
max_steps: 2
""")


def test_a_plan_through_a_blocked_approach_reports_the_collision_with_the_neighbour_by_name():
    pytest.importorskip("mujoco")
    from seeplan.physics.replay import replay
    from seeplan.world.task import Move, Plan

    plan = Plan((Move("nut", "loc_4x2", V),))
    hit = replay(_blocked("vert"), plan, hand=packaged_hand())
    assert [(c["t"], c["touched"], c["phase"]) for c in hit.collisions] == [(0, "bolt", "pick")]
    assert hit.collisions[0]["moved_mm"] > 1
    assert replay(_blocked("horiz_x"), plan, hand=packaged_hand()).collisions == []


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
    assert rel is not None and rel.name == "physics" and rel.sides == ("front",)
    for r_nut in Orientation:
        assert rel.blocks("bolt_m20_100", V, "nut_m20", r_nut)
        assert not rel.blocks("bolt_m20_100", X, "nut_m20", r_nut)
        assert not rel.blocks("bolt_m20_100", V, "nut_m20", r_nut, "left")
