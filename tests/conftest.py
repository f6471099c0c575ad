import importlib.util
import os
from pathlib import Path

import pytest
from hypothesis import settings

# The same examples on every run: a property test whose random draw hits a costly case once in a
# while made the suite's time swing by a minute; a failing example is still found and shown.
settings.register_profile("seeplan", derandomize=True)
settings.load_profile("seeplan")

from seeplan.world.loader import load_instance


def shared_pcl_dir() -> Path:
    """The real Kinect clouds: $SEEPLAN_PCL_DIR, or ../shared/data/pcl beside the
    checkout, or /work/shared/data/pcl (they are never copied into the repo)."""
    candidates = [os.environ.get("SEEPLAN_PCL_DIR"),
                  Path(__file__).resolve().parents[2] / "shared" / "data" / "pcl",
                  Path("/work/shared/data/pcl")]
    for c in candidates:
        if c and (Path(c) / "milk_cartoon_all_small_clorox.pcd").is_file():
            return Path(c)
    return Path(candidates[1])

def needs(module: str) -> None:
    """Skip unless ``module`` is installed, without importing it (``pytest.importorskip`` imports:
    a peer's engine module loads unified-planning, 5 s, which only the peer's child needs)."""
    if importlib.util.find_spec(module) is None:
        pytest.skip(f"{module} is not installed")


INSTANCES = ("instance1", "instance2", "instance3")


@pytest.fixture(params=INSTANCES)
def instance(request):
    return load_instance(request.param)


SLOW_FIRST = (  # the longest tests, longest first (`make test` prints them under --durations), started first
    "test_the_quick_study_survives_sigkill_and_resumes",
    "test_fd_finds_the_reference_shortest_length_and_its_plans_validate", "test_accuracy_on_covering_scenes",
    "test_scale_quick_writes_all_four_outputs", "test_quick_run_shows_the_papers_pattern",
    "test_every_readme_console_block_prints_what_it_shows", "test_physics_study_quick_writes_its_outputs",
    "test_symk_40_plans_of_instance1_match_clingo_below_the_longest_length",
    "test_the_planner_finds_every_shortest_plan_of_small_deep_tasks", "test_recognition_of_the_lab_objects",
    "test_kill_9_leaves_no_worker_behind_and_a_resume_loses_only_the_running_runs",
    "test_ctrl_c_and_timeout_bind_while_clingo_grounds", "test_accuracy_on_rendered_scenes",
    "test_one_account_per_episode", "test_the_lower_bound_is_admissible_and_the_levers_keep_the_shortest_length",
    "test_anytime_plans_are_feasible_never_grow_and_end_at_the_shortest", "test_bench_int_quick",
    "test_strategies_agree_with_bfs", "test_a_cycle_of_at_goals_costs_one_move_more_and_the_bound_stays_admissible",
    "test_no_planner_outlives_its_killed_caller",
    "test_ctrl_c_to_the_process_group_of_a_study_is_one_line_and_no_worker_traceback",
    "test_a_task_that_outlasts_its_timeout_while_read_leaves_the_warm_child_warm",
)


def pytest_collection_modifyitems(config, items):
    """The longest tests first, dealt round-robin to the starts of the workers' shares: xdist's
    work-stealing gives each worker one contiguous share of the collection and steals from the
    ends, so each worker starts on its part of the long tests and the short ones even out the
    finish.  The order of the rest is unchanged; no test depends on another's order."""
    workers = max(1, int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")))
    slow = sorted((it for it in items if it.originalname in SLOW_FIRST), key=lambda it: SLOW_FIRST.index(it.originalname))
    rest = [it for it in items if it.originalname not in SLOW_FIRST]
    share = -(-len(items) // workers)  # each worker's contiguous share, as xdist deals it
    out: list = []
    for w in range(workers):
        mine = slow[w::workers]
        take = max(0, share - len(mine)) if w < workers - 1 else len(rest)
        out += mine + rest[:take]
        rest = rest[take:]
    items[:] = out + rest


def toy_reach(catalogue=None, levels=False):
    """A measured reach relation made up for tests, whose verdicts read the part in the hand and
    four sides: in front (axial or diagonal), a part taller than 60 mm blocks a reach to a part
    lower than it; on the front left, a standing bolt blocks a lying part; on the right and the
    diagonal front right, a standing profile blocks a standing bolt.  With ``levels`` (format 3),
    raised neighbours too: in front, any lying part raised blocks; on the left, a lying bolt on
    a standing part blocks (a side that matters only raised)."""
    import json

    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.reach import LEVELS, SIDES, parse_reach
    from seeplan.world.shapes import Orientation

    cat = catalogue or packaged_catalogue()

    def blocked(n, rn, t, rt, side, level=0):
        if level:
            return ((side in ("front", "diagonal_front") and rn.lying)
                    or (side == "left" and level == 2 and n.body.kind == "bolt" and rn.lying))
        if side in ("front", "diagonal_front"):
            return n.height(rn) > 60 and t.height(rt) < n.height(rn)
        if side == "front_left":
            return n.body.kind == "bolt" and rn is Orientation.VERT and rt.lying
        if side in ("right", "diagonal_front_right"):
            return n.name.startswith("aluprofil") and rn is Orientation.VERT and t.body.kind == "bolt" and not rt.lying
        return False

    rows = [{"neighbour": a, "neighbour_orientation": ra.value, "target": b, "target_orientation": rb.value,
             "side": s, "level": k, "trials": 2,
             "touched": 2 * (hit := blocked(cat.shape(a), ra, cat.shape(b), rb, s, k)), "clear": not hit}
            for k in range(len(LEVELS) if levels else 1)
            for a in cat.names for ra in Orientation for b in cat.names for rb in Orientation for s in SIDES]
    data = {"format": 3 if levels else 2, "catalogue": {"name": cat.name, "content_hash": cat.content_hash},
            "hand": {}, "parameters": {"trials": 2, "min_share": 0.95}, "reaches": rows}
    return parse_reach(json.dumps(data), "toy-reach.json", cat, name="toy")


RAISED = """
name: raised_in_front
grid: {rows: 4, cols: 2}
objects:
  nut: {shape: nut_m20, at: loc_3x1, orientation: vert}
  tube: {shape: tube_r20, at: TUBE, orientation: vert}
  bolt: {shape: bolt_m20_100, at: BOLT, orientation: horiz_x}
goal:
  - at: [nut, loc_0x0]
max_steps: 4
"""


def raised_instance(raised: bool):
    """A nut to move from loc_3x1, with a lying bolt on loc_2x1 in front of it: on a standing
    tube (level 2, ``raised``) or on the table, the tube aside.  Under ``toy_reach(levels=True)``
    the raised bolt blocks the nut's reach (2 moves), the bolt on the table does not (1)."""
    from seeplan.world.loader import parse_instance

    text = RAISED.replace("TUBE", "loc_2x1" if raised else "loc_1x0").replace("BOLT", "tube" if raised else "loc_2x1")
    return parse_instance(text).under(toy_reach(levels=True))
