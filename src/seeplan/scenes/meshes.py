"""Procedural, watertight triangle meshes of the catalogue shapes.

Every mesh is built in code from the shape's nominal dimensions, in the
object's own frame: the long (symmetry) axis along +z, the base at z = 0,
centred on the z axis; metres.  Solids are lofts of closed cross-section
loops with equal vertex counts, so they are closed 2-manifolds by
construction.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import open3d as o3d

from seeplan.world.shapes import Shape

N_LOOP = 48  # vertices per cross-section loop (a multiple of 6)


@dataclass(frozen=True)
class Material:
    name: str
    rgb: tuple[float, float, float]
    dropout: float  # fraction of depth pixels a Kinect loses on this surface


BARE_STEEL = Material("bare steel", (0.63, 0.64, 0.66), 0.03)
GREY_ANODISED = Material("grey anodised", (0.72, 0.73, 0.75), 0.01)
BLACK_ANODISED = Material("black anodised", (0.13, 0.13, 0.14), 0.12)
BLACK_PLASTIC = Material("black plastic", (0.08, 0.08, 0.08), 0.10)


def material_of(shape: Shape) -> Material:
    if shape.name.startswith("aluprofil"):
        return BLACK_ANODISED if shape.name.endswith("black") else GREY_ANODISED
    if shape.name.startswith("tube"):
        return BLACK_PLASTIC
    return BARE_STEEL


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
    pts = np.array(pts)
    # rotate the index so that point 0 sits at the smallest angle, like circle()
    start = int(np.argmin(np.mod(np.arctan2(pts[:, 1], pts[:, 0]), 2 * np.pi)))
    return np.roll(pts, -start, axis=0)


def square(side: float, n: int = N_LOOP) -> np.ndarray:
    """A square resampled to ``n`` points by angle (star-shaped about the centre)."""
    a = np.arange(n) * 2 * np.pi / n
    c, s = np.cos(a), np.sin(a)
    scale = (side / 2) / np.maximum(np.abs(c), np.abs(s))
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


@lru_cache(maxsize=None)
def _mesh_for(name: str, length: float, width: float) -> o3d.geometry.TriangleMesh:
    L, W = length / 1000, width / 1000
    if name.startswith("bolt"):
        head = 0.0125
        shank = circle(0.010)
        hexa = hexagon(W)
        return loft([(shank, 0.0), (shank, L - head), (hexa, L - head), (hexa, L)])
    if name.startswith("nut"):
        bore = {"nut_m20": 0.0175, "nut_m30": 0.0262}.get(name, W * 0.57)
        return hollow(hexagon(W), circle(bore / 2), L)
    if name.startswith("tube"):
        return hollow(circle(W / 2), circle(0.010), L)
    return loft([(square(W), 0.0), (square(W), L)])


def shape_mesh(shape: Shape) -> o3d.geometry.TriangleMesh:
    """A fresh copy of the shape's mesh in its own frame (metres)."""
    m = o3d.geometry.TriangleMesh(_mesh_for(shape.name, shape.length, shape.width))
    m.paint_uniform_color(material_of(shape).rgb)
    return m
