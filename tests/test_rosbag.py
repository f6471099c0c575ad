"""ROS 1 and ROS 2 bags: the same objects as the PCD or scene frame they hold, and one-line errors."""

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from bags import ROS1, ROS2, image_messages, pointcloud2, write_bag
from conftest import shared_pcl_dir
from seeplan.cli import app
from seeplan.perception.io import read_input
from seeplan.perception.perceive import perceive
from seeplan.scenes.scene import render_to_folder
from seeplan.world.loader import load_instance

KINECT = shared_pcl_dir() / "milk_cartoon_all_small_clorox.pcd"
runner = CliRunner()


def _summary(p):
    return [(b.name, round(b.height, 5), b.points, b.cell, b.orientation) for b in p.objects]


@pytest.fixture(scope="module")
def scene1(tmp_path_factory):
    d = tmp_path_factory.mktemp("scene1")
    render_to_folder(load_instance("instance1"), d, seed=3)
    return d


@pytest.mark.parametrize("ros1", [True, False], ids=["ros1", "ros2"])
@pytest.mark.parametrize("field", ["rgb", "rgba"])
def test_pointcloud2_bag_gives_the_objects_of_the_pcd(tmp_path, ros1, field):
    if not KINECT.is_file():
        pytest.skip("real data missing")
    pcd = read_input(KINECT)
    ts = ROS1 if ros1 else ROS2
    bag = write_bag(tmp_path / ("f.bag" if ros1 else "f"), [
        ("/camera/depth_registered/points", pointcloud2(ts, pcd.xyz, pcd.rgb, pcd.image_shape, field))], ros1)
    frame = read_input(bag)
    assert frame.image_shape == (480, 640) and not frame.calibrated
    assert np.array_equal(np.isnan(frame.xyz), np.isnan(pcd.xyz))
    assert np.allclose(frame.rgb, pcd.rgb, atol=1 / 255)
    assert _summary(perceive(frame)) == _summary(perceive(pcd))


@pytest.mark.parametrize("ros1", [True, False], ids=["ros1", "ros2"])
def test_depth_and_colour_images_give_the_objects_of_the_scene(tmp_path, scene1, ros1):
    cam = json.loads((scene1 / "camera.json").read_text())
    depth = np.asarray(Image.open(scene1 / "depth.png"))
    color = np.asarray(Image.open(scene1 / "color.png"))
    ts = ROS1 if ros1 else ROS2
    d, c, info = image_messages(ts, depth, color, cam["fx"], cam["fy"], cam["cx"], cam["cy"])
    bag = write_bag(tmp_path / ("i.bag" if ros1 else "i"),
                    [("/camera/depth/image_raw", d), ("/camera/rgb/image_raw", c), ("/camera/depth/camera_info", info)],
                    ros1)
    r = runner.invoke(app, ["perceive", str(bag), "--camera", str(scene1 / "camera.json"),
                            "--task", str(scene1 / "task.yaml"), "--json"])
    assert r.exit_code == 0, r.output
    ref = runner.invoke(app, ["perceive", str(scene1), "--json"])
    got = [(o["name"], o["cell"], o["orientation"], o["points"]) for o in json.loads(r.stdout)["objects"]]
    want = [(o["name"], o["cell"], o["orientation"], o["points"]) for o in json.loads(ref.stdout)["objects"]]
    assert got == want and got[0][0] == "obj1"


def test_solve_from_a_bag(tmp_path, scene1):
    from seeplan.perception.io import read_scene_folder

    frame = read_scene_folder(scene1)
    bag = write_bag(tmp_path / "s.bag", [("/points", pointcloud2(ROS1, frame.xyz, frame.rgb, frame.image_shape))],
                    True)
    r = runner.invoke(app, ["solve", str(bag), "--task", str(scene1 / "task.yaml"),
                            "--camera", str(scene1 / "camera.json"), "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["status"] == "solved" and out["plans"][0]["length"] == 2
    assert out["stats"]["perception_queries"] == 1
    r = runner.invoke(app, ["solve", str(bag), "--task", str(scene1 / "task.yaml")])
    assert r.exit_code == 2 and "--camera" in r.stderr


def _one_line_error(r, *needles):
    lines = r.stderr.strip().splitlines()
    assert r.exit_code == 2 and len(lines) == 1, r.output
    assert "Traceback" not in r.output
    for n in needles:
        assert n in lines[0], lines[0]


def test_bag_errors_are_one_line(tmp_path, scene1):
    depth = np.asarray(Image.open(scene1 / "depth.png"))
    color = np.asarray(Image.open(scene1 / "color.png"))
    d, c, _ = image_messages(ROS2, depth, color, 525, 525, 319.5, 239.5)
    bag = write_bag(tmp_path / "noinfo", [("/depth", d), ("/rgb", c)], False)
    _one_line_error(runner.invoke(app, ["perceive", str(bag)]), "CameraInfo", "Image topics: /depth, /rgb")
    _one_line_error(runner.invoke(app, ["perceive", str(bag), "--topic", "/points"]),
                    "/points", "PointCloud2 topics: none", "/depth")
    frame = read_input(scene1)
    pc = pointcloud2(ROS2, frame.xyz, frame.rgb, frame.image_shape)
    two = write_bag(tmp_path / "two", [("/a", pc), ("/b", pc)], False)
    _one_line_error(runner.invoke(app, ["perceive", str(two)]), "--topic", "/a, /b")
    _one_line_error(runner.invoke(app, ["perceive", str(two), "--topic", "/a", "--index", "3"]), "/a", "message 3")
    corrupt = tmp_path / "corrupt.bag"
    corrupt.write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 8)
    _one_line_error(runner.invoke(app, ["perceive", str(corrupt)]), "corrupt.bag")
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "metadata.yaml").write_text("rosbag2_bagfile_information: [1, 2\n")
    _one_line_error(runner.invoke(app, ["perceive", str(broken)]), "broken")
    _one_line_error(runner.invoke(app, ["perceive", str(scene1), "--topic", "/a"]), "ROS bags")


def test_perceive_reads_the_scene_task_file(scene1):
    r = runner.invoke(app, ["perceive", str(scene1), "--json"])
    assert r.exit_code == 0
    assert [o["name"] for o in json.loads(r.stdout)["objects"]][0] == "obj1"


def test_query_latency_where_it_cannot_apply(scene1):
    _one_line_error(runner.invoke(app, ["plan", str(scene1), "--strategy", "int", "--query-latency", "0.1"]),
                    "--query-latency")
    _one_line_error(runner.invoke(app, ["experiment", "--query-latency", "0.1", "--out", str(Path("/tmp/x"))]),
                    "--query-latency")
