"""Synthetic Kinect scenes: meshes, camera, placement, sensor model, folder format."""

import json

import numpy as np
import open3d as o3d
import pytest
from PIL import Image
from typer.testing import CliRunner

from seeplan.cli import app
from seeplan.scenes.camera import Camera
from seeplan.scenes.folder import backproject
from seeplan.scenes.meshes import shape_mesh
from seeplan.scenes.scene import render_state, render_to_folder
from seeplan.scenes.sensor import SensorModel, axial_sigma, quantise_disparity
from seeplan.world import Grid
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.loader import load_instance

CATALOGUE = packaged_catalogue().shapes  # the packaged shapes, by name

FILES = ("color.png", "depth.png", "camera.json", "cloud.pcd", "truth.json", "preview.png")


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_meshes_are_watertight_with_nominal_size(name):
    s = CATALOGUE[name]
    m = shape_mesh(s)
    assert m.is_watertight() and m.get_volume() > 0
    ext = m.get_axis_aligned_bounding_box().get_extent() * 1000
    assert ext[2] == pytest.approx(s.length, abs=0.01)
    assert min(ext[0], ext[1]) == pytest.approx(s.width, abs=0.01)


def test_default_camera_sees_every_cell_from_far_enough():
    g = Grid()
    cam = Camera.default(g)
    corners = np.array([[(x + dx) * g.pitch, (y + dy) * g.pitch, z]
                        for x in range(g.rows) for y in range(g.cols)
                        for dx in (-0.5, 0.5) for dy in (-0.5, 0.5) for z in (0.0, 0.12)])
    uv, depth = cam.project(corners)
    assert (uv[:, 0] > 0).all() and (uv[:, 0] < 639).all()
    assert (uv[:, 1] > 0).all() and (uv[:, 1] < 479).all()
    centres = np.array([[c.x * g.pitch, c.y * g.pitch, 0] for c in g.cells])
    assert np.linalg.norm(centres - cam.position, axis=1).min() >= 0.55
    down = np.degrees(np.arcsin(-cam.table_from_camera[2, 2]))
    assert 35 <= down <= 55


def _table_points(problem, sensor, seed=0):
    frame, cam, _ = render_state(problem, seed=seed, sensor=sensor)
    pts_c = backproject(frame.depth_mm / 1000.0, cam)
    T = cam.table_from_camera
    pts = pts_c @ T[:3, :3].T + T[:3, 3]
    on_table = (frame.object_ids == -1) & np.isfinite(pts[..., 2]) & (np.abs(pts[..., 2]) < 0.02)
    on_table &= (pts[..., 0] > -0.3) & (pts[..., 0] < 0.75) & (pts[..., 1] > -0.35) & (pts[..., 1] < 0.55)
    return frame, cam, pts, pts_c, on_table


def test_ideal_table_plane_fits_the_table_frame():
    _, _, pts, _, on = _table_points(load_instance("instance1"), SensorModel.ideal())
    assert on.sum() > 50_000
    assert np.sqrt(np.mean(pts[on][:, 2] ** 2)) < 0.001


def test_noisy_table_residual_matches_the_model():
    frame, cam, pts, pts_c, on = _table_points(load_instance("instance2"), SensorModel())
    # depth residual along the ray, against the exact plane z = 0
    rays = pts_c / pts_c[..., 2:3]
    dirs = rays @ cam.table_from_camera[:3, :3].T
    t_plane = -cam.position[2] / dirs[..., 2]
    z = pts_c[..., 2]
    band = on & (z > 0.6) & (z < 1.0)
    resid = (z - t_plane)[band]
    rms = np.sqrt(np.mean(resid**2))
    assert 0.001 <= rms <= 0.003
    # the model: axial sigma at 45° incidence plus disparity steps of 2.85e-3 z²
    zb = z[band]
    model = np.sqrt(np.mean(axial_sigma(zb, np.radians(45)) ** 2 + (2.85e-3 * zb**2) ** 2 / 12))
    assert rms == pytest.approx(model, rel=0.35)


@pytest.mark.parametrize("name", ["instance1", "instance2", "instance3"])
@pytest.mark.parametrize("ideal", [True, False])
def test_each_object_back_projects_into_its_cell(name, ideal):
    p = load_instance(name)
    sensor = SensorModel.ideal() if ideal else SensorModel()
    frame, cam, placements = render_state(p, seed=5, sensor=sensor)
    pts_c = backproject(frame.depth_mm / 1000.0, cam)
    T = cam.table_from_camera
    pts = pts_c @ T[:3, :3].T + T[:3, 3]
    g = p.problem.grid
    for i, pl in enumerate(placements):
        mine = (frame.object_ids == i) & np.isfinite(pts[..., 2])
        assert mine.sum() > 50, pl.obj
        xy = pts[mine][:, :2]
        cell = g.cell(pl.cell)
        centre = np.array([cell.x, cell.y]) * g.pitch
        assert np.linalg.norm(np.median(xy, axis=0) - centre) < g.pitch / 2, pl.obj
        inside = np.all(np.abs(xy - centre) <= g.pitch / 2 + 0.02, axis=1)
        assert inside.mean() > 0.95, pl.obj


def test_folder_files_sizes_and_types(tmp_path):
    render_to_folder(load_instance("instance1"), tmp_path, seed=1)
    assert all((tmp_path / f).is_file() for f in FILES)
    color = np.asarray(Image.open(tmp_path / "color.png"))
    depth = np.asarray(Image.open(tmp_path / "depth.png"))
    assert color.shape == (480, 640, 3) and color.dtype == np.uint8
    assert depth.shape == (480, 640) and depth.dtype == np.uint16
    assert 0.3 < (depth > 0).mean() < 1.0
    cam = json.loads((tmp_path / "camera.json").read_text())
    assert (cam["width"], cam["height"], cam["fx"], cam["cy"]) == (640, 480, 525.0, 239.5)
    assert cam["depth_scale"] == 1000.0 and cam["grid"] == {"rows": 5, "cols": 3, "pitch": 0.12}
    assert np.allclose(np.array(cam["table_from_camera"])[3], [0, 0, 0, 1])
    pcd = o3d.io.read_point_cloud(str(tmp_path / "cloud.pcd"), remove_nan_points=False,
                                  remove_infinite_points=False)
    xyz = np.asarray(pcd.points)
    assert xyz.shape == (640 * 480, 3)
    assert np.isnan(xyz[:, 2]).sum() == (depth == 0).sum()
    k = (depth.reshape(-1) > 0)
    assert np.allclose(xyz[k, 2], depth.reshape(-1)[k] / 1000.0, atol=1e-6)
    assert pcd.has_colors()
    truth = json.loads((tmp_path / "truth.json").read_text())
    assert truth["instance"]["name"] == "instance1"
    assert truth["objects"]["sco1"]["cell"] == "loc_0x0"
    assert np.asarray(truth["objects"]["sco1"]["table_from_object"]).shape == (4, 4)
    assert Image.open(tmp_path / "preview.png").size == (1280, 480)


def test_same_seed_identical_bytes_other_seed_differs(tmp_path):
    p = load_instance("instance3")
    for d, seed in (("a", 4), ("b", 4), ("c", 5)):
        render_to_folder(p, tmp_path / d, seed=seed)
    for f in FILES:
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
    assert (tmp_path / "a" / "depth.png").read_bytes() != (tmp_path / "c" / "depth.png").read_bytes()


def test_sensor_effects_each_switch_off():
    p = load_instance("instance1")
    ideal, _, _ = render_state(p, seed=2, sensor=SensorModel.ideal())
    noisy, _, _ = render_state(p, seed=2, sensor=SensorModel())
    assert (noisy.depth_mm == 0).sum() > (ideal.depth_mm == 0).sum()  # shadows, dropout, grazing
    assert not np.array_equal(ideal.color, noisy.color)
    v = (ideal.depth_mm > 0) & (noisy.depth_mm > 0)
    assert np.abs(ideal.depth_mm[v].astype(int) - noisy.depth_mm[v]).mean() > 0.5


def test_stacked_object_rests_on_its_support():
    inst = load_instance("instance3")
    p = inst.problem
    s = p.init.moved("sco1", "loc_4x2", p.init.ori_is["sco1"])
    s = s.moved("obj2", "loc_0x0", p.init.ori_is["obj2"]).moved("obj1", "obj2", p.init.ori_is["obj2"])
    from seeplan.scenes.placement import place

    placed = {pl.obj: pl for pl in place(p.grid, dict(inst.shapes), s, seed=0)}
    assert placed["obj1"].top_z == pytest.approx(0.040)
    assert placed["obj1"].cell == "loc_0x0"


def test_quantisation_and_range():
    z = np.array([0.6, 1.0, 2.0])
    q = quantise_disparity(z)
    assert np.all(np.abs(q - z) <= 2.85e-3 * z**2)
    assert len(np.unique(quantise_disparity(np.linspace(0.999, 1.001, 50)))) <= 2


runner = CliRunner()


def test_render_cli(tmp_path):
    r = runner.invoke(app, ["render", "instance2", "-o", str(tmp_path / "s"), "--seed", "1", "--ideal"])
    assert r.exit_code == 0 and r.stdout.strip() == str(tmp_path / "s")
    assert json.loads((tmp_path / "s" / "truth.json").read_text())["ideal"] is True


def test_render_cli_after_a_plan(tmp_path):
    plan = runner.invoke(app, ["plan", "instance1", "--json"])
    (tmp_path / "plan.json").write_text(plan.stdout)
    r = runner.invoke(app, ["render", "instance1", "-o", str(tmp_path / "s"), "--after", str(tmp_path / "plan.json")])
    assert r.exit_code == 0
    truth = json.loads((tmp_path / "s" / "truth.json").read_text())
    assert truth["objects"]["obj1"]["cell"] == "loc_2x1"


@pytest.mark.parametrize("args", [["render", "nope", "-o", "/tmp/x"], ["render", "instance1", "-o", "/proc/no/dir"]])
def test_render_cli_bad_input(args):
    r = runner.invoke(app, args)
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1
