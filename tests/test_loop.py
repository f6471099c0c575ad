"""The robot's loop (`seeplan run`): episodes in MuJoCo, faults, the study."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("mujoco")

import seeplan  # noqa: E402
from seeplan.cli import app  # noqa: E402
from seeplan.endtoend.faults import FaultError, Faults, parse_faults  # noqa: E402

runner = CliRunner()


@pytest.mark.parametrize("spec, expected", [
    ("none", Faults()),
    ("", Faults()),
    ("recognition=0.05,placement=5,knock=1", Faults(0.05, (5.0, 5.0), 1, 0.0)),
    ("recognition=0.2,placement=8,3,knock=2,drop=0.1", Faults(0.2, (8.0, 3.0), 2, 0.1)),
    ("drop=1", Faults(drop=1.0)),
])
def test_fault_lists_parse(spec, expected):
    assert parse_faults(spec) == expected
    assert parse_faults(expected.label()) == expected  # the label is a fault list again


@pytest.mark.parametrize("spec, says", [
    ("wind=3", "unknown fault"), ("recognition=1.5", "probability"), ("drop=-0.1", "probability"),
    ("placement=-1", "negative"), ("placement=nan", "finite"), ("knock=1.5", "count"), ("knock=x", "number"),
    ("recognition=0.1,recognition=0.2", "twice"), ("placement", "NAME=VALUE"),
])
def test_bad_fault_lists_are_refused(spec, says):
    with pytest.raises(FaultError, match=says):
        parse_faults(spec)


@pytest.fixture(scope="module")
def paper_int():
    return {n: seeplan.plan(n, strategy="int") for n in ("instance1", "instance2", "instance3")}


@pytest.mark.parametrize("name", ["instance1", "instance2", "instance3"])
def test_no_faults_the_loop_does_what_plan_does(name, paper_int):
    """Under no faults: success, with the moves of the shortest plan and INT's queries in `plan`."""
    ep = seeplan.run(name)
    expected = paper_int[name]
    assert ep.success, ep.reason
    assert ep.replans == 0
    assert ep.moves == len(expected.plans[0])
    assert ep.queries == expected.stats.perception_queries
    assert ep.looks == ep.moves + 1
    data = ep.to_json()
    for field in ("instance", "strategy", "prior", "stability", "faults", "seed", "success", "reason", "moves",
                  "replans", "queries", "looks", "time_s", "steps"):
        assert field in data
    assert set(data["time_s"]) == {"render", "perception", "recognition", "planning", "simulation"}
    assert all(st["matched"] for st in data["steps"][1:])


def test_a_wrong_recognition_exposed_by_a_look_is_asked_again():
    """Seeded: some of instance3's objects are taken for other shapes; the first look after a move
    shows one of them at a height its believed shape does not give (alone, or under the moved
    part), so the step does not end as predicted; that shape is forgotten, asked again (rightly)
    and the episode succeeds.  (The seed picks the scene and the wrong answers: one whose wrong
    answer fits the part's measured size, so that it is not asked again at once.)"""
    ep = seeplan.run("instance3", faults="recognition=0.3", seed=5, stability="rule")
    steps = ep.to_json()["steps"]
    wrong = {a.split()[0] for a in steps[0]["asked"] if a.endswith("(wrong)")}
    failed = next(k for k, st in enumerate(steps) if st["matched"] is False)
    again = [a for a in steps[failed]["asked"] if a.split()[0] in wrong]
    assert again and not again[0].endswith("(wrong)"), (wrong, steps[failed]["asked"])  # asked again, right
    from seeplan.endtoend.record import step_account
    assert "not as its shape says" in step_account(ep.steps[failed])  # the printed line says why
    assert ep.success, ep.reason


def test_open_loop_acts_blind():
    ep = seeplan.run("instance1", faults="knock=1", seed=2, closed=False)
    assert ep.looks == 1 and ep.replans == 0
    assert ep.reason  # success or not, one line says why


def test_run_writes_the_episode_and_its_storyboard(tmp_path):
    out = tmp_path / "ep"
    r = runner.invoke(app, ["run", "instance1", "--faults", "knock=1", "--seed", "5", "--out", str(out)])
    data = json.loads((out / "episode.json").read_text())
    assert r.exit_code == (0 if data["success"] else 1), r.output
    assert data["faults"] == "knock=1" and data["loop"] == "closed"
    assert (out / "storyboard.png").stat().st_size > 10_000


def test_run_json_is_one_object_and_the_exit_code_is_the_verdict():
    r = runner.invoke(app, ["run", "instance2", "--json"])
    data = json.loads(r.stdout)
    assert r.exit_code == (0 if data["success"] else 1)
    assert data["stability"]["name"] == "physics"


@pytest.mark.parametrize("args, says", [
    (["instance1", "--faults", "wind=1"], "unknown fault"),
    (["instance1", "--faults", "drop=2"], "probability"),
    (["instance1", "--faults", "placement=-3"], "negative"),
    (["--episodes", "0", "--out", "OUT"], "give 1.."),
    (["instance1", "--out", "/proc/seeplan-out"], "--out"),
    (["--quick"], "--out"),
    ([], "INSTANCE"),
    (["no-such-instance"], "no-such-instance"),
])
def test_run_bad_input_is_one_line(args, says, tmp_path):
    args = [str(tmp_path / "o") if a == "OUT" else a for a in args]
    r = runner.invoke(app, ["run", *args])
    assert r.exit_code == 2, r.output
    assert r.stderr.startswith("seeplan: ") and r.stderr.count("\n") == 1 and says in r.stderr, r.stderr


def test_a_recognizer_that_raises_or_hangs_is_one_line(tmp_path, monkeypatch):
    (tmp_path / "badrec.py").write_text(
        "import time\n"
        "def raises(cluster, candidates):\n    raise RuntimeError('no model')\n"
        "def hangs(cluster, candidates):\n    time.sleep(60)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    for fn, extra in (("raises", []), ("hangs", ["--recognizer-timeout", "0.5"])):
        start = time.monotonic()
        r = runner.invoke(app, ["run", "instance1", "--recognizer", f"badrec:{fn}", *extra])
        assert r.exit_code == 2, r.output
        assert r.stderr.startswith("seeplan: ") and r.stderr.count("\n") == 1, r.stderr
        assert time.monotonic() - start < 50  # the hanging one is cut off, not waited for


def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_the_quick_study_survives_sigkill_and_resumes(tmp_path):
    """`seeplan run --quick`: killed with SIGKILL after its first episode, a second run finishes
    with nothing lost or run twice, then writes the report.  The killed run is in one process: a
    killed pool leaving no worker behind is the one runner's (cli.study, experiments.executors),
    tested with the experiment's pool (tests/test_experiments.py)."""
    out = tmp_path / "loop"
    cmd = [str(Path(sys.executable).parent / "seeplan"), "run", "--quick", "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    runs = out / "runs.jsonl"
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and (not runs.exists() or not runs.read_text().splitlines()):
        time.sleep(0.1)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = _records(runs)
    assert len(before) >= 1
    r = runner.invoke(app, ["run", "--quick", "--out", str(out), "--json", "--workers", "1"])  # in this process
    assert r.exit_code == 0, r.output
    after = _records(runs)
    keys = [(x["instance"], x["faults"], x["stability"], x["loop"], x["seed"]) for x in after]
    assert len(keys) == len(set(keys))  # nothing run twice
    assert after[: len(before)] == before  # nothing lost or redone
    assert len(after) == 2 * 2 * 2  # episodes × levels × (closed, open), --quick: physics only
    summary = json.loads(r.stdout)
    assert summary["episodes"] == len(after)
    for name in ("runs.csv", "summary.md", "fig_success.png"):
        assert (out / name).stat().st_size > 100
    assert "closed" in (out / "summary.md").read_text()
    # the deep family of --quick (a tower of 3 among 16 on 8x6) succeeds with no faults, as the shallow one does
    for family in ("shallow", "towers"):
        cell = summary["families"][f"none | {after[0]['stability']} | closed | {family}"]
        assert cell["rate"] == 1.0 and cell["shortest"] == cell["successes"], (family, cell)


def test_one_account_per_episode(tmp_path):
    """The printed lines, episode.json and the summary agree on moves, replans and events, and a
    fault's words say what it changed: on an episode that is knocked, replans three times and
    succeeds (seed 3; an episode that fails names its reason at its last step)."""
    out = tmp_path / "ep"
    r = runner.invoke(app, ["run", "instance3", "--faults", "recognition=0.2,placement=8,knock=2,drop=0.1",
                            "--seed", "3", "--stability", "rule", "--out", str(out)])
    data = json.loads((out / "episode.json").read_text())
    lines = r.output.splitlines()
    moves = [ln for ln in lines if ln.startswith("  move(")]
    last = next(ln for ln in lines if ln.startswith(("success:", "failure:")))
    steps = data["steps"][1:]
    assert len(moves) == len(steps) == data["moves"] and f"{data['moves']} moves" in last
    replans = sum(st["replanned"] for st in steps)
    assert replans == data["replans"] == sum("; replanned:" in ln for ln in moves)
    assert f"{replans} replan" in last
    for st, ln in zip(steps, moves, strict=True):
        if st.get("event", "").startswith("knock") and ": as predicted" in ln:
            assert "came to rest as it was" in st["event"], ln
    if not data["success"]:
        assert steps[-1]["end"] == data["reason"] and moves[-1].endswith(data["reason"])


@pytest.mark.parametrize("family", ["crowded", "rearrange"])
def test_a_deep_task_succeeds_with_no_faults(family):
    """One seeded episode of a deep family at its loop size (a tower of 3 among 12 on 5x3; 4 objects
    to each other's cells among 12 on 6x4), in the shortest plan's moves.  Towers are in the quick
    study; two towers among 20 in the loop study (docs/loop-families)."""
    from seeplan.experiments.loop_study import LOOP_VARIANTS
    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.families import family_instance
    from seeplan.world.stability import packaged_relation

    cat = packaged_catalogue()
    ep = seeplan.run(family_instance(LOOP_VARIANTS[family][0], 1, cat, packaged_relation(cat)))
    assert ep.success, ep.reason
    assert ep.moves == ep.first_plan and ep.replans == 0


HIDDEN_BEHIND_TOWER = """
name: hidden_behind_tower
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_s40_100_black, at: loc_1x0, orientation: vert}
  obj2: {shape: aluprofil_s40_100_gray, at: loc_0x2, orientation: horiz_y}
  obj3: {shape: aluprofil_s40_100_black, at: loc_4x0, orientation: horiz_x}
  obj4: {shape: aluprofil_f20_100_gray, at: loc_3x1, orientation: horiz_x}
  obj5: {shape: nut_m30, at: loc_2x2, orientation: vert}
goal:
  - below: [obj1, obj2]
  - below: [obj2, obj3]
  - below: [obj4, obj5]
  - orientation: [obj2, vert]
  - orientation: [obj3, vert]
max_steps: 4
"""


def test_a_goal_hidden_behind_a_tower_is_verified_from_the_other_side():
    """Episode 152: the goal's tower hid another goal column from the robot's side; the goal,
    seen but not shown, was placed again twice and failed.  Now the robot looks from the grid's
    other side: the goal is shown there, with no repair and no replan."""
    from seeplan.world.loader import parse_instance

    ep = seeplan.run(parse_instance(HIDDEN_BEHIND_TOWER))
    assert ep.success, ep.reason
    assert ep.moves == ep.first_plan == 3 and ep.replans == 0
    assert "shown from the grid's other side" in " ".join(ep.steps[-1].look["partial"])


def test_a_leaning_top_is_placed_again_or_named_never_taken_for_the_goal(monkeypatch):
    """After the last move of instance3's tower, the top is tipped 15 degrees: it slides down beside
    the tower, and the look, which cannot tell it apart, keeps it where it was believed.  The goal is
    seen but not verified: the loop places it again and succeeds, or ends in a named failure; never
    in 'the goal is seen' with the goal false.  (Under the paper's rule: its plan ends with a
    standing bolt on two lying profiles, a top that can lean and stay.)"""
    from scipy.spatial.transform import Rotation

    from seeplan.endtoend.robot import Robot

    act = Robot.act
    leaned: list[str] = []

    def act_then_lean(self, m, repair_at=None):
        slip = act(self, m, repair_at)
        if len(self.ep.steps) == (self.ep.first_plan or 0) and not leaned:  # the last move of the first plan
            body = self.body[m.obj]
            pose = self.world.pose(body)
            pose[:3, :3] = Rotation.from_rotvec([np.radians(15), 0, 0]).as_matrix() @ pose[:3, :3]
            pose[2, 3] += 0.01
            self.world.set_pose(body, pose)
            self.world.settle()
            leaned.append(m.obj)
        return slip

    monkeypatch.setattr(Robot, "act", act_then_lean)
    ep = seeplan.run("instance3", stability="rule")
    assert leaned
    assert "does not hold in the simulator" not in ep.reason, ep.reason
    repairs = [st for st in ep.steps if st.repair]
    assert repairs and repairs[0].repair.startswith(leaned[0])  # the top was not taken for the goal
    if ep.success:
        assert ep.moves == ep.first_plan + len(repairs)
    else:
        assert ep.reason.startswith("the goal is seen but not verified"), ep.reason


def test_a_look_that_misses_a_fault_never_reads_as_predicted(tmp_path):
    """A knock tips instance3's top after its last move; the look still sees it standing.  The
    printed line says the look matched but the simulator does not (so does episode.json's truth),
    and every plain 'as predicted' is true in the simulator."""
    out = tmp_path / "ep"
    r = runner.invoke(app, ["run", "instance3", "--faults", "recognition=0.05,placement=5,knock=1", "--seed", "5",
                            "--out", str(out)])
    steps = json.loads((out / "episode.json").read_text())["steps"][1:]
    lines = [ln for ln in r.output.splitlines() if ln.startswith("  move(")]
    missed = [ln for ln in lines if "seen as predicted, but not so in the simulator" in ln]
    assert missed and "knock" in missed[0], lines
    for st, ln in zip(steps, lines, strict=True):
        if ": as predicted" in ln:
            assert st["truth"] == st["predicted"], ln


def test_the_study_draws_its_instances_by_count_not_by_time(monkeypatch, tmp_path):
    """Which seed a study episode's task comes from is decided by a conflict budget: a clock that
    runs a thousand times fast (a loaded machine) draws the same deep instance.  Each verdict is
    cached: drawn again with the search broken, the same instance, from the cache."""
    import itertools

    from seeplan.experiments import loop_study
    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.stability import packaged_relation

    cat = packaged_catalogue()
    s = loop_study.LoopStudySettings(episodes=4, relations=(packaged_relation(cat),), catalogue=cat,
                                     tasks=("crowded",))
    monkeypatch.setenv("SEEPLAN_CACHE_DIR", str(tmp_path / "calm"))
    calm = loop_study.study_instance(0, s).name
    assert list((tmp_path / "calm").glob("solvable-*.json"))
    with monkeypatch.context() as m:
        m.setattr(loop_study.Planner, "attempt", lambda *a: pytest.fail("searched again"))
        loop_study.study_instance.cache_clear()
        assert loop_study.study_instance(0, s).name == calm
    monkeypatch.setenv("SEEPLAN_CACHE_DIR", str(tmp_path / "loaded"))  # searched afresh under the fast clock
    ticks = itertools.count(0, 1000.0)
    monkeypatch.setattr(time, "monotonic", lambda: next(ticks))
    monkeypatch.setattr(time, "perf_counter", lambda: next(ticks))
    loop_study.study_instance.cache_clear()  # drawn again, not recalled
    assert loop_study.study_instance(0, s).name == calm


FIRST_LOOKS = [  # the study's episodes whose first look once ended them before the first move, one per rule
    (46, "loc_7x5"),  # a tube alone at the far corner, cut into two layers of 44 and 35 points (so was 129's profile)
    (92, "loc_0x2"),  # a bolt lying alone, 35 mm high: its shank's width made it two profiles
    (156, "loc_5x5"),  # a profile standing, its foot hidden behind the part in front: seemed to float (so did 109's tube)
]


@pytest.mark.parametrize("k, cell", FIRST_LOOKS)
def test_the_first_look_sees_each_lone_part_once(k, cell):
    """A layer the task does not name must show, in its upper half, the points a part alone must;
    a part's width is its widest slice's; a part far off or with its foot hidden, alone in its
    cell and as high as a part stands, is a part.  Each episode's first look sees every object, and
    one at ``cell``."""
    from seeplan.endtoend.record import LoopSettings
    from seeplan.endtoend.robot import Robot
    from seeplan.experiments.loop_study import FAMILIES, LOOP_SEED, LoopStudySettings, _db, study_instance
    from seeplan.perception.track import columns_of
    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.stability import packaged_relation

    cat = packaged_catalogue()
    rel = packaged_relation(cat)
    inst = study_instance(k, LoopStudySettings(relations=(rel,), catalogue=cat, tasks=FAMILIES)).under(rel)
    problem, _ = Robot(inst, LoopSettings(seed=LOOP_SEED + k), _db(cat)).first_look()  # raises when any is missed
    assert len(columns_of(problem.init)[cell]) == 1


def test_a_part_knocked_over_on_its_goal_is_placed_again_as_planned():
    """Episode 50 of the loop study (shallow, the middle fault level): a knock tipped o1, placed
    standing on sco3, over; it lay leaning, and was placed again lying, as it was seen, twice, and
    leaned again each time.  It is placed again as the plan placed it, and the goal holds."""
    from seeplan.endtoend.faults import parse_faults
    from seeplan.endtoend.loop import run_episode
    from seeplan.endtoend.record import LoopSettings
    from seeplan.experiments.loop_study import FAMILIES, LOOP_SEED, LoopStudySettings, _db, study_instance
    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.stability import packaged_relation

    cat = packaged_catalogue()
    rel = packaged_relation(cat)
    inst = study_instance(50, LoopStudySettings(relations=(rel,), catalogue=cat, tasks=FAMILIES)).under(rel)
    faults = parse_faults("recognition=0.05,placement=5,knock=1")
    ep = run_episode(inst, LoopSettings(faults=faults, seed=LOOP_SEED + 50, timeout=120), _db(cat))
    assert ep.success, ep.reason
    assert any(st.event and st.event.startswith("knock: o1 tipped over") for st in ep.steps)


def test_a_part_hidden_since_it_was_recognised_is_recalled_not_lost():
    """A shape asked again of a part that this look does not show (a part fell on it) is the
    answer of the look that last showed it; a part never recognised ends the episode by name."""
    from seeplan.endtoend.asking import EpisodeOver, TimedSource
    from seeplan.world.catalogue import packaged_catalogue

    class Unseen:
        def recognise(self, obj):
            raise KeyError(obj)

    nut = packaged_catalogue().shape("nut_m20")
    src = TimedSource(Unseen(), {"recognition": 0.0}, {"o7": nut})
    assert src.recognise("o7") == nut and src.recalled == ["o7"]
    with pytest.raises(EpisodeOver, match="cannot tell apart: o8 is not seen"):
        src.recognise("o8")


def test_a_replan_past_its_cap_asks_the_goal_shapes_again_of_a_new_look():
    """A search that runs past its cap (every replan over 15 s in the study ended in failure:
    refuting horizon after horizon under a wrong answer) forgets the shapes it asked and the
    goal parts', looks again from the grid's other side, and plans; the last try is uncapped,
    and the planning time counts every try."""
    from seeplan.endtoend.record import LoopSettings
    from seeplan.endtoend.robot import Robot
    from seeplan.perception import models
    from seeplan.world.stability import RULE

    inst = seeplan.load_instance("instance1").under(RULE)
    robot = Robot(inst, LoopSettings(), models.get(inst.catalogue))
    problem, perception = robot.first_look()
    goal = sorted(problem.goal.names() & set(problem.objects))
    robot.known = {o: inst.shapes[robot.body[o]] for o in goal}
    looked_at: list = []
    asked: list[set[str]] = []  # what each try asked before its cap stopped it (how far it got is timing)
    once = robot._plan_once

    def counted(pr, pe, cap):
        looked_at.append(pe)
        out = once(pr, pe, cap)
        asked.append({o.split()[0] for o in robot.asked})
        return out

    robot._plan_once = counted  # type: ignore[method-assign]
    plan = robot.plan(problem, perception, cap=1e-6)
    assert plan is not None and len(plan) == len(seeplan.plan(inst, stability=RULE).result.best.plan)  # shortest
    assert robot.ep.doubted[:len(set(goal) | asked[0])] == sorted(set(goal) | asked[0])  # the goal's, and what it asked
    assert looked_at[0] is perception and looked_at[1] is not perception  # the second try: a new look
    assert robot.last_plan_s is not None and robot.last_plan_s > 0


TOWER = """name: tower2
grid: {rows: 5, cols: 3}
objects:
  obj1: {shape: aluprofil_s40_100_gray, at: loc_3x1, orientation: horiz_x}
  obj2: {shape: nut_m20, at: loc_4x2, orientation: vert}
  obj3: {shape: tube_r20, at: loc_0x2, orientation: vert}
goal:
  - below: [loc_1x1, obj1]
  - below: [obj1, obj2]
max_steps: 3
"""


def test_a_goal_tower_that_cannot_stand_by_the_shapes_known_is_asked_again_before_the_search(tmp_path):
    """A wrong answer that leaves a goal tower no way to stand part on part (a bolt, which offers
    no top, at its foot) is asked again of new looks, with the tower's other parts, before any
    search, until two answers agree: the top's second answer agrees with its first, the foot's
    needs a third; the plan is then the shortest, and no try ran under the wrong answer."""
    from seeplan.endtoend.record import LoopSettings
    from seeplan.endtoend.robot import Robot
    from seeplan.perception import models
    from seeplan.world.stability import RULE

    (tmp_path / "tower2.yaml").write_text(TOWER)
    inst = seeplan.load_instance(tmp_path / "tower2.yaml").under(RULE)
    robot = Robot(inst, LoopSettings(), models.get(inst.catalogue))
    problem, perception = robot.first_look()
    name = {robot.body[o]: o for o in problem.objects}  # the instance's names to the look's
    foot, top = name["obj1"], name["obj2"]
    robot.known = {foot: inst.catalogue.shapes["bolt_m20_100"], top: inst.shapes["obj2"]}
    tried: list[tuple[dict, int]] = []  # what each try began knowing, and the queries asked by then
    once = robot._plan_once

    def counted(pr, pe, cap):
        tried.append((dict(robot.known), robot.ep.queries))
        return once(pr, pe, cap)

    robot._plan_once = counted  # type: ignore[method-assign]
    plan = robot.plan(problem, perception)
    assert robot.ep.doubted == sorted([foot, top])
    assert tried and tried[0][0][foot] == robot.confirmed[foot] == inst.shapes["obj1"]  # before the first try
    assert tried[0][1] == 3  # the foot asked twice more, the top once
    assert plan is not None and len(plan) == 2


def test_a_first_plan_past_its_cap_asks_every_shape_and_searches_on_uncapped():
    """A first plan's search past its cap (INT at depth, finding what to ask, or searching under a
    wrong answer): every part's shape is asked, as PRE asks them, and confirmed by a new look (two
    answers agree), and the search goes on uncapped to the shortest plan."""
    from seeplan.endtoend.record import LoopSettings
    from seeplan.endtoend.robot import Robot
    from seeplan.perception import models
    from seeplan.world.stability import RULE

    inst = seeplan.load_instance("instance1").under(RULE)
    robot = Robot(inst, LoopSettings(), models.get(inst.catalogue))
    problem, perception = robot.first_look()
    caps: list = []
    once = robot._plan_once

    def counted(pr, pe, cap):
        caps.append(cap)
        return once(pr, pe, cap)

    robot._plan_once = counted  # type: ignore[method-assign]
    plan = robot.plan(problem, perception, cap=1e-6, ask_all=True)
    assert plan is not None and len(plan) == len(seeplan.plan(inst, stability=RULE).result.best.plan)
    assert caps == [1e-6, None] and set(robot.known) == set(problem.objects)
    assert sorted(robot.ep.doubted) == sorted(robot.confirmed) == sorted(problem.objects)
    assert robot.ep.queries >= 2 * len(problem.objects)  # no faults: each confirmed by its second answer


def test_an_answer_that_does_not_fit_the_size_seen_is_asked_again_of_a_new_look():
    """A part measured too large for the answer (a nut, for a part the look measured as a profile)
    is asked once more, of a new look; the second answer is taken when it fits, else the first."""
    from seeplan.endtoend.asking import TimedSource
    from seeplan.world.catalogue import packaged_catalogue

    cat = packaged_catalogue()
    nut, profile = cat.shape("nut_m20"), cat.shape("aluprofil_s40_100_gray")

    class Says:
        def __init__(self, shape):
            self.shape = shape

        def recognise(self, obj):
            return self.shape

    fits = {"o1": frozenset({profile.name})}
    looks: list[str] = []
    src = TimedSource(Says(nut), {"recognition": 0.0}, {}, fits, lambda: looks.append("new") or Says(profile))
    assert src.recognise("o1") == profile and src.second == ["o1"] and src.taken == {"o1"}
    assert src.recognise("o2") == nut and src.second == ["o1"]  # nothing measured: not asked again
    assert looks == ["new"]  # one new look, made on first need
    stubborn = TimedSource(Says(nut), {"recognition": 0.0}, {}, fits, lambda: Says(nut))
    assert stubborn.recognise("o1") == nut and stubborn.second == ["o1"] and not stubborn.taken


def test_a_slipped_grasp_is_known_from_the_empty_hand_and_the_move_made_again(tmp_path):
    """A grasp that slips leaves the part at its source; the gripper tells the robot its hand is
    empty, so the look is compared with the state before the move, and the move is made again
    (no replan, no doubted shape); the episode still reaches its goal."""
    out = tmp_path / "ep"
    r = runner.invoke(app, ["run", "instance3", "--faults", "drop=0.5", "--seed", "1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    steps = json.loads((out / "episode.json").read_text())["steps"]
    slipped = [k for k, st in enumerate(steps) if "fell at its source" in (st.get("event") or "")]
    assert slipped, "the case under test: a grasp slipped"
    for k in slipped:
        st = steps[k]
        assert st["predicted"] == steps[k - 1]["seen"]  # the state before the move, not after it
        if st.get("again"):
            assert steps[k + 1]["move"] == st["move"]
    assert any(steps[k].get("again") for k in slipped)
    assert "the move is made again" in r.output


def test_a_column_that_gave_way_is_learned_from_its_lowest_part_out_of_place():
    """The loop's learning (no fault to blame): a top that fell off teaches its pair; a middle part
    that slid off under the new top teaches its stack's load; unknown shapes teach nothing."""
    from types import SimpleNamespace

    from seeplan.endtoend.robot import Robot
    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.shapes import Orientation as R
    from seeplan.world.stability import packaged_relation
    from seeplan.world.state import State
    from seeplan.world.task import Move

    cat = packaged_catalogue()
    f20, s40 = cat.shape("aluprofil_f20_100_black"), cat.shape("aluprofil_s40_100_black")
    before = State.of({"a": "loc_0x0", "b": "a", "c": "loc_2x0"}, {"a": R.HORIZ_X, "b": R.VERT, "c": R.HORIZ_X})
    m = Move("c", "b", R.VERT)

    def learn(seen_at, known):
        robot = SimpleNamespace(known=known, relation=packaged_relation(cat), ep=SimpleNamespace(learned=[]))
        seen = State.of(seen_at, {"a": R.HORIZ_X, "b": R.VERT, "c": R.HORIZ_X})
        Robot.learn_fall(robot, before, m, seen)  # type: ignore[arg-type]
        return robot

    top_fell = learn({"a": "loc_0x0", "b": "a", "c": "loc_1x0"}, {"a": s40, "b": s40, "c": f20})
    assert not top_fell.relation.stands(f20.name, R.VERT, s40.name, R.VERT)
    assert top_fell.ep.learned == ["c lying vert on b lying vert gave way under 0 part(s)"]
    slid = learn({"a": "loc_0x0", "b": "loc_1x0", "c": "loc_1x1"}, {"a": s40, "b": f20, "c": f20})
    assert slid.relation.bears(f20.name, R.VERT, s40.name, R.HORIZ_X) == 0  # b gave way under c
    assert slid.ep.learned == ["b lying vert on a lying horiz_x gave way under 1 part(s)"]
    unknown = learn({"a": "loc_0x0", "b": "a", "c": "loc_1x0"}, {"a": s40, "b": s40})
    assert unknown.ep.learned == [] and unknown.relation == packaged_relation(cat)
