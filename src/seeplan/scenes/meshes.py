"""Procedural, watertight triangle meshes of the catalogue shapes.

Every mesh is built in code from the shape's nominal dimensions, in the
object's own frame: the long (symmetry) axis along +z, the base at z = 0,
centred on the z axis; metres.  Solids are lofts of closed cross-section
loops with equal vertex counts, so they are closed 2-manifolds by
construction.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import open3d as o3d

from seeplan.cache import cached_path
from seeplan.files import write_atomic
from seeplan.world.shapes import Body, Shape

N_LOOP = 48  # vertices per cross-section loop (a multiple of 6)


@dataclass(frozen=True)
class Material:
    name: str
    rgb: tuple[float, float, float]
    dropout: float  # fraction of depth pixels a Kinect loses on this surface


def material_of(shape: Shape) -> Material:
    """The shape's surface, from its catalogue entry (sRGB colour and dropout)."""
    return Material(shape.name, tuple(c / 255 for c in shape.color), shape.dropout)  # type: ignore[arg-type]


def circle(radius: float, n: int = N_LOOP) -> np.ndarray:
    a = np.arange(n) * 2 * np.pi / n
    return np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)


def hexagon(across_flats: float, n: int = N_LOOP) -> np.ndarray:
    """A regular hexagon resampled to ``n`` points, counter-clockwise, with one
    flat facing +x (so a lying nut rests on a flat), starting near angle 0."""
    r = across_flats / np.sqrt(3)  # circumradius
    corners = np.array([[r * np.cos(a), r * np.sin(a)] for a in np.radians(30 + 60 * np.arange(7))])
    per = n // 6
    pts = []
    for i in range(6):
        for k in range(per):
            pts.append(corners[i] + (corners[i + 1] - corners[i]) * k / per)
    pts = np.array(pts)  # type: ignore[assignment]
    # rotate the index so that point 0 sits at the smallest angle, like circle()
    start = int(np.argmin(np.mod(np.arctan2(pts[:, 1], pts[:, 0]), 2 * np.pi)))  # type: ignore[call-overload]
    return np.roll(pts, -start, axis=0)


def square(side: float, n: int = N_LOOP) -> np.ndarray:
    """A square resampled to ``n`` points by angle (star-shaped about the centre)."""
    return rectangle(side, side, n)


def rectangle(width: float, depth: float, n: int = N_LOOP) -> np.ndarray:
    """A ``width`` (x) × ``depth`` (y) rectangle resampled to ``n`` points by angle."""
    a = np.arange(n) * 2 * np.pi / n
    c, s = np.cos(a), np.sin(a)
    scale = 1.0 / np.maximum(np.abs(c) / (width / 2), np.abs(s) / (depth / 2))
    return np.stack([c * scale, s * scale], axis=1)


def _strip(a0: int, b0: int, n: int, flip: bool = False) -> list[list[int]]:
    """Triangles joining loop a (vertices a0..a0+n-1) to loop b."""
    tris = []
    for i in range(n):
        j = (i + 1) % n
        t1, t2 = [a0 + i, a0 + j, b0 + j], [a0 + i, b0 + j, b0 + i]
        tris += [t1[::-1], t2[::-1]] if flip else [t1, t2]
    return tris


def _mesh(vertices: list[np.ndarray], triangles: list[list[int]]) -> o3d.geometry.TriangleMesh:
    m = o3d.geometry.TriangleMesh(
        o3d.utility.Vector3dVector(np.vstack(vertices)),
        o3d.utility.Vector3iVector(np.array(triangles, dtype=np.int32)),
    )
    m.compute_vertex_normals()
    return m


def loft(loops: list[tuple[np.ndarray, float]]) -> o3d.geometry.TriangleMesh:
    """A solid through cross-section loops (2-D points, z), capped at both ends."""
    n = len(loops[0][0])
    verts = [np.column_stack([xy, np.full(n, z)]) for xy, z in loops]
    verts.append(np.array([[0.0, 0.0, loops[0][1]], [0.0, 0.0, loops[-1][1]]]))
    tris: list[list[int]] = []
    for k in range(len(loops) - 1):
        tris += _strip(k * n, (k + 1) * n, n)
    bottom, top = len(loops) * n, len(loops) * n + 1
    last = (len(loops) - 1) * n
    for i in range(n):
        j = (i + 1) % n
        tris.append([bottom, j, i])
        tris.append([top, last + i, last + j])
    return _mesh(verts, tris)


def hollow(outer: np.ndarray, inner: np.ndarray, length: float) -> o3d.geometry.TriangleMesh:
    """A prism of the ring between two loops (a nut, a tube)."""
    n = len(outer)
    verts = [np.column_stack([xy, np.full(n, z)]) for xy, z in
             ((outer, 0.0), (outer, length), (inner, 0.0), (inner, length))]
    o0, o1, i0, i1 = 0, n, 2 * n, 3 * n
    tris = _strip(o0, o1, n) + _strip(i0, i1, n, flip=True)
    tris += _strip(o1, i1, n) + _strip(i0, o0, n)
    return _mesh(verts, tris)


class MeshError(ValueError):
    """A catalogue mesh that cannot be used; ``str()`` is one line naming the file."""


@lru_cache(maxsize=256)
def _geometry(body: Body, length: float, width: float, depth: float) -> tuple[np.ndarray, ...]:
    """The shape's vertices, triangles and vertex normals, built once: read-only arrays
    (every caller gets its own mesh from them, none can change what the next one gets)."""
    m = _build(body, length, width, depth)
    arrays = tuple(np.array(a) for a in (m.vertices, m.triangles, m.vertex_normals))
    for a in arrays:
        a.flags.writeable = False
    return arrays


def _build(body: Body, length: float, width: float, depth: float) -> o3d.geometry.TriangleMesh:
    L, W, D = length / 1000, width / 1000, depth / 1000
    mm = 1 / 1000
    if body.kind == "bolt":
        head = body.head_height * mm  # type: ignore[operator]
        shank = circle(body.shank_diameter * mm / 2)  # type: ignore[operator]
        hexa = hexagon(W)
        return loft([(shank, 0.0), (shank, L - head), (hexa, L - head), (hexa, L)])
    if body.kind == "hex_prism":
        if body.inner_diameter is None:
            return loft([(hexagon(W), 0.0), (hexagon(W), L)])
        return hollow(hexagon(W), circle(body.inner_diameter * mm / 2), L)
    if body.kind == "tube":
        return hollow(circle(W / 2), circle(body.inner_diameter * mm / 2), L)  # type: ignore[operator]
    if body.kind == "cylinder":
        return loft([(circle(W / 2), 0.0), (circle(W / 2), L)])
    if body.kind == "mesh":
        return read_mesh(mesh_file(body), (length, width, depth))
    return loft([(rectangle(W, D), 0.0), (rectangle(W, D), L)])


def mesh_file(body: Body) -> str:
    """The mesh's file: the one the catalogue named, or, where that path does
    not exist (a remote worker), the catalogue's copy of its bytes written
    once into the cache folder."""
    assert body.mesh is not None
    if Path(body.mesh).is_file() or body.mesh_data is None:
        return body.mesh
    path = cached_path("mesh", Path(body.mesh).suffix.lower(), sha256=hashlib.sha256(body.mesh_data).hexdigest())
    if not path.is_file():
        write_atomic(path, lambda f: f.write(body.mesh_data or b""))
    return str(path)


MAX_TRIANGLES = 500_000  # a catalogue mesh; a RoboCup part needs a few thousand


def declared_triangles(path: str) -> int:
    """How many triangles the file holds, read without loading it: a binary STL's count, a PLY
    header's face element, or the facets of an ASCII STL or the faces of an OBJ (counted in the
    bytes).  0 when the file cannot be read (the loader says why)."""
    import re

    try:
        with open(path, "rb") as f:
            head = f.read(84)
            if path.lower().endswith(".stl") and not head.lstrip().startswith(b"solid"):
                return int.from_bytes(head[80:84], "little") if len(head) == 84 else 0
            if path.lower().endswith(".ply"):
                header = (head + f.read(4096)).split(b"end_header")[0]
                m = re.search(rb"element face (\d+)", header)
                return int(m.group(1)) if m else 0
            data = head + f.read()
    except OSError:
        return 0
    return data.count(b"facet normal") if path.lower().endswith(".stl") else data.count(b"\nf ")


def closed(triangles: np.ndarray) -> bool:
    """Watertight in the sense the renderer and the physics need: every edge
    is shared by exactly two triangles (linear time; Open3D's
    ``is_watertight`` also tests self-intersection, quadratically, which took
    minutes on a million triangles)."""
    t = np.asarray(triangles, dtype=np.int64)
    edges = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges[:, 0] * (int(t.max()) + 1) + edges[:, 1], return_counts=True)
    return bool(np.all(counts == 2))


def read_mesh(path: str, dims_mm: tuple[float, float, float]) -> o3d.geometry.TriangleMesh:
    """A catalogue mesh (STL/OBJ/PLY, millimetres, long axis along z), checked
    watertight and against the entry's dimensions (within 5 %), moved to the
    object frame: centred on the z axis, base at z = 0, metres."""
    if not path.lower().endswith((".stl", ".obj", ".ply")):
        raise MeshError(f"{path}: a catalogue mesh must be STL, OBJ or PLY")
    declared = declared_triangles(path)
    if declared > MAX_TRIANGLES:  # counted before loading: a huge file is refused in a second, not minutes
        raise MeshError(f"{path}: {declared} triangles, more than the {MAX_TRIANGLES} a catalogue mesh "
                        "may have (simplify it)")
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        m = o3d.io.read_triangle_mesh(path)  # type: ignore[arg-type]
    if len(m.triangles) == 0:
        raise MeshError(f"{path}: no triangles (unreadable or empty mesh)")
    if len(m.triangles) > MAX_TRIANGLES:
        raise MeshError(f"{path}: {len(m.triangles)} triangles, more than the {MAX_TRIANGLES} a catalogue mesh "
                        "may have (simplify it)")
    if not np.all(np.isfinite(np.asarray(m.vertices))):
        raise MeshError(f"{path}: a vertex coordinate is not a finite number")
    m.remove_duplicated_vertices()
    if not closed(np.asarray(m.triangles)):
        raise MeshError(f"{path}: the mesh is not watertight")
    lo, hi = m.get_min_bound(), m.get_max_bound()
    size = hi - lo  # x, y, z in mm
    want = np.array([dims_mm[1], dims_mm[2], dims_mm[0]])
    if np.any(np.abs(size - want) > 0.05 * want):
        raise MeshError(f"{path}: the mesh measures {size[2]:.3g}×{size[0]:.3g}×{size[1]:.3g} mm "
                        f"(z×x×y), not the entry's length×width×depth {dims_mm[0]:g}×{dims_mm[1]:g}×{dims_mm[2]:g}")
    m.translate([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    m.scale(1 / 1000, center=(0, 0, 0))
    m.compute_vertex_normals()
    return m


def check_meshes(shapes) -> None:
    """Raise MeshError for the first shape whose mesh cannot be used."""
    for shape in shapes:
        if shape.body.kind == "mesh":
            _geometry(shape.body, shape.length, shape.width, shape.depth)


def shape_mesh(shape: Shape) -> o3d.geometry.TriangleMesh:
    """A fresh mesh of the shape in its own frame (metres), the caller's to change."""
    vertices, triangles, normals = _geometry(shape.body, shape.length, shape.width, shape.depth)
    m = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices.copy()),
                                  o3d.utility.Vector3iVector(triangles.copy()))
    m.vertex_normals = o3d.utility.Vector3dVector(normals.copy())
    m.paint_uniform_color(material_of(shape).rgb)
    return m


def shape_vertices(shape: Shape) -> np.ndarray:
    """The vertices (N, 3) of the shape's mesh in its own frame, metres (read-only)."""
    return _geometry(shape.body, shape.length, shape.width, shape.depth)[0]
