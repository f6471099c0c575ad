"""Bottom-up perception on rendered scenes and on a real Kinect frame."""

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from conftest import shared_pcl_dir
from seeplan.cli import app
from seeplan.perception.associate import TaskSpec
from seeplan.perception.evaluate import score_bottom_up
from seeplan.perception.io import PerceptionError, read_input
from seeplan.perception.localize import Blob, FrameEdges, orientation_from_extents, partial_reason
from seeplan.perception.perceive import _ambiguities, perceive, to_problem
from seeplan.scenes.scene import render_to_folder
from seeplan.world.loader import load_instance, load_problem, parse_instance
from seeplan.world.random_instances import random_instance
from seeplan.world.shapes import Orientation

REAL = shared_pcl_dir()
KINECT = REAL / "milk_cartoon_all_small_clorox.pcd"
runner = CliRunner()
V, X, Y = Orientation.VERT, Orientation.HORIZ_X, Orientation.HORIZ_Y


def standing_or_long(shape, r):
    """The principal-extent rule misreads short round objects lying down (a nut
    on its edge, a tube); top-down recognition refines those."""
    return r is V or not shape.name.startswith(("nut", "tube"))


def _rendered(root, instances, first_seed: int) -> list:
    out = []
    for k, inst in enumerate(instances):
        p = inst.problem
        d = root / p.name
        render_to_folder(inst, d, seed=first_seed + k)
        out.append((p, d, json.loads((d / "truth.json").read_text())["objects"]))
    return out


@pytest.fixture(scope="module")
def papers(tmp_path_factory):
    """The paper's three instances rendered (what most tests here read)."""
    return _rendered(tmp_path_factory.mktemp("papers"), [load_instance(f"instance{i}") for i in (1, 2, 3)], 77)


@pytest.fixture(scope="module")
def scenes(papers, tmp_path_factory):
    """The paper's three and 20 random instances rendered (the accuracy test: rendered only by
    the test worker that runs it)."""
    more = [random_instance(500 + i, allowed=standing_or_long) for i in range(20)]
    return papers + _rendered(tmp_path_factory.mktemp("scenes"), more, 77 + len(papers))


def test_accuracy_on_rendered_scenes(scenes):
    score = score_bottom_up(d for _, d, _ in scenes)
    assert score.total >= 60
    assert score.found == score.total
    assert score.cell_ok >= 0.99 * score.total
    assert score.orientation_ok >= 0.98 * score.total
    assert score.false == 0 and score.ambiguous == 0


def test_names_follow_the_documented_order(papers):
    task = TaskSpec(objects={"obj1": {"near": "loc_0x1"}})
    p1 = perceive(read_input(papers[0][1]), task)
    assert {b.name: b.cell for b in p1.objects} == {"obj1": "loc_0x1", "sco1": "loc_0x0", "sco2": "loc_2x2"}
    task2 = TaskSpec(objects={"obj1": {"near": "loc_0x0"}})
    p2 = perceive(read_input(papers[1][1]), task2)
    assert {b.name: b.cell for b in p2.objects} == {"obj1": "loc_0x0", "sco1": "loc_4x2", "sco2": "loc_4x0"}


def test_as_instance_reproduces_the_initial_state(papers):
    truth_problem, d, _ = papers[2]  # instance3
    task = TaskSpec(
        name="instance3",
        objects={"obj1": {"near": "loc_3x1"}, "obj2": {"near": "loc_2x2"}, "obj3": {"near": "loc_4x0"}},
        goal=[{"below": ["loc_0x0", o]} for o in ("obj1", "obj2", "obj3")],
        max_steps=4,
    )
    p = to_problem(perceive(read_input(d), task), task)
    assert p.init == truth_problem.init
    assert p.max_steps == 4


def test_points_are_kept_as_frame_indices(papers):
    _, d, truth = papers[0]
    cloud = read_input(d)
    result = perceive(cloud)
    for b in result.objects:
        assert b.indices.dtype.kind == "i" and b.indices.max() < 640 * 480
        assert np.all(np.isfinite(cloud.xyz[b.indices]))


def test_real_kinect_frame_three_standing_objects():
    if not KINECT.is_file():
        pytest.skip(f"real Kinect data not found at {KINECT}")
    result = perceive(read_input(KINECT))
    assert not result.cloud.calibrated
    assert len(result.objects) == 3
    assert all(b.orientation is V for b in result.objects)
    heights = sorted(b.height for b in result.objects)
    assert 0.19 <= heights[0] and heights[-1] <= 0.28
    assert all(b.cell is None for b in result.objects)
    assert result.support.plane.inliers > 50_000


def test_support_alone_is_not_a_plane():
    if not (REAL / "milk_color.pcd").is_file():
        pytest.skip("real data missing")
    with pytest.raises(PerceptionError, match="no plane"):
        perceive(read_input(REAL / "milk_color.pcd"))


def test_orientation_rule():
    ax_x, ax_y = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    assert orientation_from_extents(0.11, (0.03, 0.03), ax_x) is V  # standing bolt
    assert orientation_from_extents(0.03, (0.11, 0.03), ax_x) is X
    assert orientation_from_extents(0.03, (0.11, 0.03), ax_y) is Y
    assert orientation_from_extents(0.02, (0.05, 0.046), ax_x) is V  # a nut lying on its face
    # a nut on its edge: its axis is the short footprint direction, across the principal axis
    assert orientation_from_extents(0.033, (0.036, 0.022), ax_x) is Y
    assert orientation_from_extents(0.033, (0.036, 0.022), ax_y) is X
    assert orientation_from_extents(0.049, (0.051, 0.031), ax_y) is X  # an M30 nut on its edge
    assert orientation_from_extents(0.033, (0.049, 0.031), ax_x) is X  # a lying tube: its long axis
    assert orientation_from_extents(0.102, (0.056, 0.049), ax_x) is V  # a standing S40, seen diagonally


def _blob(cell, name="a", notes=()):
    return Blob(np.arange(3), np.zeros(3), 0.1, np.array([1.0, 0]), (0.03, 0.03), np.zeros(3),
                cell=cell, name=name, notes=list(notes))


def test_two_objects_in_one_cell_are_ambiguous():
    msgs = _ambiguities([_blob("loc_1x1", "sco1"), _blob("loc_1x1", "sco2"), _blob("loc_0x0", "sco3")])
    assert len(msgs) == 1 and "loc_1x1" in msgs[0] and "sco1" in msgs[0]


def test_border_clusters_are_partial():
    class S:
        points = np.zeros((640 * 480, 3))

    edges = FrameEdges.of(np.ones((480, 640), bool))
    blob = _blob("loc_0x0")
    blob.indices = np.array([0, 1, 641])
    assert partial_reason(blob, S, edges) == "touches frame edge"
    blob.indices = np.array([100 * 640 + 300])
    assert partial_reason(blob, S, edges) is None
    S.points = np.full((640 * 480, 3), 0.1)
    assert partial_reason(blob, S, edges) == "does not stand on the support"


def test_the_edge_of_the_valid_band_is_the_frame_edge():
    valid = np.ones((480, 640), bool)
    valid[:, 610:] = False  # a Kinect's dead band along the right border
    valid[:, :200][:100] = False  # a region that sees nothing is not a band
    edges = FrameEdges.of(valid)
    px = lambda v, u: np.array([v * 640 + u])  # noqa: E731
    assert edges.touches(px(240, 608)) and not edges.touches(px(240, 600))
    assert not edges.touches(px(50, 201))  # beside the large empty region: not cut by the frame
    assert edges.touches(px(479, 300)) and edges.touches(px(240, 1))


def test_perceive_cli_json_image_and_instance(papers, tmp_path):
    d = papers[0][1]
    task = tmp_path / "task.yaml"
    task.write_text("name: t1\nobjects: {obj1: {near: loc_0x1}}\ngoal: [{below: [loc_2x1, obj1]}]\nmax_steps: 3\n")
    r = runner.invoke(app, ["perceive", str(d), "--task", str(task), "--json", "--image", str(tmp_path / "o.png")])
    assert r.exit_code == 0
    out = json.loads(r.stdout)
    assert out["calibrated"] is True and out["plane"]["inliers"] > 10_000
    assert {o["name"] for o in out["objects"]} == {"obj1", "sco1", "sco2"}
    o = out["objects"][0]
    assert set(o) >= {"name", "cell", "orientation", "centroid", "height", "extents", "color", "points"}
    assert Image.open(tmp_path / "o.png").size == (640, 480)
    r = runner.invoke(app, ["perceive", str(d), "--task", str(task), "--as-instance"])
    assert r.exit_code == 0
    inst = parse_instance(r.stdout)
    assert inst.problem.init == load_problem("instance1").init
    assert inst.unknown_shapes == inst.problem.objects


def _copy_scene(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for f in ("color.png", "depth.png", "camera.json"):
        (dst / f).write_bytes((src / f).read_bytes())
    return dst


def test_perceive_bad_inputs(papers, tmp_path):
    src = papers[0][1]
    cases = []
    cases.append(tmp_path / "missing")
    corrupt = _copy_scene(src, tmp_path / "corrupt")
    (corrupt / "depth.png").write_bytes(b"not a png")
    cases.append(corrupt)
    small = _copy_scene(src, tmp_path / "small")
    Image.fromarray(np.zeros((240, 320), np.uint16)).save(small / "depth.png")
    cases.append(small)
    empty = _copy_scene(src, tmp_path / "empty")
    Image.fromarray(np.zeros((480, 640), np.uint16)).save(empty / "depth.png")
    cases.append(empty)
    nan_pcd = tmp_path / "nan.pcd"
    nan_pcd.write_text("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                       "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\nnan nan nan\nnan nan nan\n")
    cases.append(nan_pcd)
    for path in cases:
        r = runner.invoke(app, ["perceive", str(path)])
        assert r.exit_code == 2, (path, r.output)
        assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.output


def test_task_object_not_found(papers, tmp_path):
    task = tmp_path / "task.yaml"
    task.write_text("objects: {obj1: {near: loc_4x1}}\n")
    r = runner.invoke(app, ["perceive", str(papers[0][1]), "--task", str(task)])
    assert r.exit_code == 2 and "obj1" in r.stderr and "loc_4x1" in r.stderr


def test_perception_is_deterministic(papers):
    cloud = read_input(papers[2][1])
    a, b = perceive(cloud).to_json(), perceive(cloud).to_json()
    a.pop("time_s"), b.pop("time_s")
    assert a == b


def _cut(cloud, width: int, band: int):
    """The organized frame cut to ``width`` columns, the last ``band`` of them without depth."""
    h, w = cloud.image_shape
    xyz = cloud.xyz.reshape(h, w, 3)[:, :width].copy()
    xyz[:, width - band:] = np.nan
    rgb = cloud.rgb.reshape(h, w, 3)[:, :width]
    return type(cloud)(xyz.reshape(-1, 3), rgb.reshape(-1, 3), (h, width), None, None, "cut")


def test_real_frame_objects_cut_by_the_valid_band_are_partial():
    path = REAL / "milk_cartoon_all_small_clorox.pcd"
    if not path.is_file():
        pytest.skip("real data missing")
    cloud = read_input(path)
    whole = perceive(cloud)
    assert len(whole.objects) == 3
    edges = FrameEdges.of(cloud.valid().reshape(cloud.image_shape))
    assert edges.last_col.max() < 639 and edges.first_col.min() > 0  # the real dead band
    assert not any(edges.touches(b.indices) for b in whole.objects)
    right = max(whole.objects, key=lambda b: np.divmod(b.indices, 640)[1].max())
    u_max = int(np.divmod(right.indices, 640)[1].max())
    cut = perceive(_cut(cloud, u_max + 20, 40))  # a 40-pixel dead band through the rightmost object
    assert len(cut.objects) == 2
    assert any(why == "touches frame edge" for _, why in cut.partial)


def test_round_trip_of_every_shape_and_orientation(tmp_path):
    """Every catalogue shape in every orientation, twice (other cells, other
    seeds): the perceived cell and orientation are the rendered ones."""
    from seeplan.world.random_instances import covering_instances

    seen, wrong = set(), []
    for k, inst in enumerate(covering_instances(12, seed=4400)):
        d = tmp_path / str(k)
        render_to_folder(inst, d, seed=4500 + k)
        truth = json.loads((d / "truth.json").read_text())["objects"]
        found = {b.cell: b for b in perceive(read_input(d)).objects}
        for t in truth.values():
            seen.add((t["shape"], t["orientation"]))
            b = found.get(t["cell"])
            if b is None or b.orientation.value != t["orientation"]:
                wrong.append((t["shape"], t["orientation"], t["cell"], b and b.orientation.value))
    assert len(seen) == 24
    assert wrong == []
