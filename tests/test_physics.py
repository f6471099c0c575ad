"""Physics: the MuJoCo models, obvious pairs, plan replays, bad input (the full table is in make physics)."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

mujoco = pytest.importorskip("mujoco")

from seeplan.cli import app  # noqa: E402
from seeplan.physics.models import build, density, ring_pieces  # noqa: E402
from seeplan.physics.replay import replay  # noqa: E402
from seeplan.physics.table import run_pair  # noqa: E402
from seeplan.planning.planner import plan_problem  # noqa: E402
from seeplan.planning.validate import validate_plan  # noqa: E402
from seeplan.world import Orientation  # noqa: E402
from seeplan.world.catalogue import packaged_catalogue  # noqa: E402
from seeplan.world.loader import load_instance  # noqa: E402
from seeplan.world.task import Move, Plan  # noqa: E402

CATALOGUE = packaged_catalogue().shapes  # the packaged shapes, by name
STEEL, ALUMINIUM = 7850.0, 2700.0  # kg/m³, as the packaged catalogue says
BORES = {"nut_m20": 0.0175, "nut_m30": 0.0262, "tube_r20": 0.020}  # m

V, X, Y = Orientation.VERT, Orientation.HORIZ_X, Orientation.HORIZ_Y
runner = CliRunner()


def _mass(name):
    model, _ = build([("a", CATALOGUE[name], np.eye(4))])
    return model.body("a").mass[0]


def test_masses_follow_the_material_and_the_volume():
    assert density(CATALOGUE["nut_m20"]) == STEEL and density(CATALOGUE["tube_r20"]) == ALUMINIUM
    f20 = CATALOGUE["aluprofil_f20_100_gray"]
    assert _mass(f20.name) == pytest.approx(0.020 * 0.020 * 0.100 * ALUMINIUM, rel=1e-6)
    bolt = 0.0125 * (math.sqrt(3) / 2) * 0.030**2 + math.pi * 0.010**2 * 0.100
    assert _mass("bolt_m20_100") == pytest.approx(bolt * STEEL, rel=0.01)
    nut = ((math.sqrt(3) / 2) * 0.046**2 - math.pi * (BORES["nut_m30"] / 2) ** 2) * 0.0256
    assert _mass("nut_m30") == pytest.approx(nut * STEEL, rel=0.03)  # the bore's chords fill a little


@pytest.mark.parametrize("name", ["nut_m20", "nut_m30", "tube_r20"])
def test_rings_keep_their_hole(name):
    shape = CATALOGUE[name]
    pts = np.vstack(ring_pieces(shape))
    r = np.hypot(pts[:, 0], pts[:, 1])
    bore = BORES[name] / 2
    assert r.min() >= bore * math.cos(math.pi / 12) - 1e-9  # no piece reaches into the bore
    assert r.max() == pytest.approx(shape.width / 1000 / (math.sqrt(3) if name.startswith("nut") else 2), rel=1e-6) \
        or r.max() == pytest.approx(shape.width / 2000, rel=1e-6)
    assert pts[:, 2].min() == 0 and pts[:, 2].max() == pytest.approx(shape.length / 1000)


def test_a_nut_on_a_nut_is_stable():
    r = run_pair(CATALOGUE["nut_m30"], V, CATALOGUE["nut_m30"], V)
    assert r.rule and r.physics and r.trials_stable == r.trials == 20


def test_a_bolt_on_a_standing_bolts_head_falls():
    bolt = CATALOGUE["bolt_m20_100"]
    r = run_pair(bolt, X, bolt, V)
    assert not r.rule and not r.physics and r.max_displacement_mm > 20


def test_instance3_plan_replays_as_predicted():
    inst = load_instance("instance3")
    plan = plan_problem(inst.problem, inst.shapes).plans[0]
    r = replay(inst, plan)
    assert r.matches and len(r.steps) == 4 and all(s.settled for s in r.steps)


# A blind plan of instance 3 (NONE returned it on main before issue 14's encoding change): the
# bolt lying across the nut, then the two profiles on the lying bolt.
BLIND3 = Plan((Move("obj3", "sco1", Y), Move("obj1", "obj3", X), Move("obj2", "obj1", X)))


def test_instance3_blind_plan_falls():
    inst = load_instance("instance3")
    assert validate_plan(inst.problem, BLIND3) and not validate_plan(inst.problem, BLIND3, inst.shapes)
    r = replay(inst, BLIND3)
    assert not r.matches and not r.steps[0].fell and "obj1" in r.steps[1].fell


def test_simulate_cli(tmp_path):
    plan = tmp_path / "p.json"
    plan.write_text(runner.invoke(app, ["plan", "instance3", "--json"]).stdout)
    r = runner.invoke(app, ["simulate", str(plan), "--json", "--out", str(tmp_path / "frames")])
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["matches"] is True
    assert (tmp_path / "frames" / "strip.png").stat().st_size > 1000
    blind = tmp_path / "b.json"
    blind.write_text(json.dumps({"instance": "instance3", "plans": [BLIND3.to_dict()]}))  # no relation: the rule's
    assert runner.invoke(app, ["simulate", str(blind), "--stability", "rule"]).exit_code == 1


@pytest.mark.parametrize("content, args, needle", [
    ("not json", [], "not JSON"),
    ('{"instance": "instance3"}', [], "plans"),
    ('{"instance": "instance3", "plans": []}', [], "plans.0"),
    ('{"plans": [{"steps": []}]}', [], "--instance"),
    ('{"instance": "nosuch", "plans": [{"steps": []}]}', [], "nosuch"),
    ('{"instance": "instance3", "plans": [{"steps": [{"object": "obj1", "to": "obj1", "orientation": "vert"}]}]}',
     [], "does not run"),
])
def test_simulate_bad_input(tmp_path, content, args, needle):
    f = tmp_path / "p.json"
    f.write_text(content)
    r = runner.invoke(app, ["simulate", str(f), *args])
    assert r.exit_code == 2 and needle in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.output


def test_physics_study_quick_writes_its_outputs(tmp_path):
    r = runner.invoke(app, ["physics", "study", "--quick", "--workers", "1", "--out", str(tmp_path)])  # in this process
    assert r.exit_code == 0, r.output
    data = json.loads((tmp_path / "study.json").read_text())
    recs = data["records"]
    assert {x["relation"] for x in recs} == {"rule", "physics"} and len(recs) == 2 * 11
    assert not [x for x in recs if x["status"] == "error"], [x.get("message") for x in recs]
    assert any(x["tower"] >= 3 and x["replayed"] is not None for x in recs)
    md = (tmp_path / "study.md").read_text()
    assert "| physics |" in md and "What the rule costs" in md
    assert (tmp_path / "fig_replay.png").stat().st_size > 5000
    reach = json.loads((tmp_path / "reach_study.json").read_text())  # the reach side: a shallow and a deep task
    assert [x["family"] for x in reach["records"]] == ["shallow", "crowded"]
    assert not [x for x in reach["records"] if "message" in x], reach["records"]
    assert all(x["physics"]["length"] is not None and "clean" in x["physics"] for x in reach["records"])
    for x in reach["records"]:  # --quick carries out up to one other shortest plan, of the first's length
        assert len(x["physics"]["others"]) <= 1
        assert all(len(o["plan"]) == x["physics"]["length"] and "clean" in o for o in x["physics"]["others"])
    assert set(reach["agreement"]) >= {"front", "diagonal_front"} and reach["summary"]["all"]["instances"] == 2
    assert "| crowded |" in (tmp_path / "reach_study.md").read_text()
    assert (tmp_path / "fig_reach.png").stat().st_size > 5000


def test_the_reach_summary_counts_plans_that_fell_untouched_and_stand_as_a_lift_and_place():
    from seeplan.experiments.reach_study import reach_report, reach_summary

    recs = [{"instance": f"i{k}", "family": "towers", "physics": p} for k, p in enumerate(
        [{"clean": False, "collisions": [], "kinematic_matches": True},
         {"clean": False, "collisions": [], "kinematic_matches": False},
         {"clean": False, "collisions": [{"t": 0}]}, {"clean": True}])]
    f = reach_summary(recs)
    assert f["all"]["fell_untouched_kinematic"] == [1, 2] and f["all"]["physics_clean"] == [1, 4]
    assert "fell with the hand touching nothing: 2; of those, 1 replay as predicted" in reach_report(f, {})


def test_the_reach_summary_counts_other_plans_and_placements_apart_from_the_first():
    """Other shortest plans of an instance, and a blind rejection's placements carried out again, have
    figures of their own; the planner's first plan and the first placement keep theirs."""
    from seeplan.experiments.reach_study import reach_report, reach_summary

    recs = [{"instance": f"i{k}", "family": "towers", "physics": {"clean": c}} for k, c in enumerate(
        [False, False, False, True])]
    f = reach_summary(recs)
    assert f["all"]["physics_clean_every"] == [1, 4] and "Every shortest plan" not in reach_report(f, {})
    recs[3]["physics"]["others"] = [{"clean": False}, {"clean": True}]
    recs[0]["physics"]["others"] = [{"clean": True}]
    f = reach_summary(recs)
    assert f["all"]["physics_clean"] == [1, 4] and f["all"]["physics_clean_every"] == [3, 7]
    assert f["all"]["physics_clean_all_of_instance"] == [0, 4]
    assert "the same length: 3 of 7 (42.9%) touch nothing" in reach_report(f, {})
    # blind rejections carried out again in other placements: counted apart from the first placement's figure
    recs[0]["blind"] = {"measured": [9, 10], "collided": True, "again": [True, False]}
    recs[1]["blind"] = {"measured": [1, 10], "collided": False, "again": [False, True]}
    recs[2]["blind"] = {"measured": [2, 10], "collided": False, "again": [False, False]}
    f = reach_summary(recs)
    assert f["all"]["blind_collide"] == [1, 3] and f["all"]["blind_collide_any"] == [2, 3]
    assert f["all"]["blind_placements_mostly"] == [2, 3] and f["all"]["blind_placements_seldom"] == [1, 6]
    assert "2 of 3 (66.7%) collide in at least one of their placements" in reach_report(f, {})
