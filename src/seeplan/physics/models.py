"""Catalogue objects as MuJoCo bodies, from the renderer's geometry.

Each body is built in the object's own frame, as :mod:`seeplan.scenes.meshes`
builds its mesh: the long (symmetry) axis along +z, the base at z = 0,
metres, at the catalogue's dimensions, with the renderer's cross-section
loops (``hexagon``, ``circle``, ``square``).  Placed by the renderer's own
pose function (:mod:`seeplan.scenes.placement`).

Bodies follow the catalogue entry's ``body``.  Concave parts are a **union
of convex primitives**, never a convex hull: a nut (``hex_prism`` with a
bore) or a ``tube`` is a ring of ``RING_PIECES`` convex prisms, each bounded
by its stretch of the outer loop and a chord of the bore, so the hole stays
open (the chord sits at most 1 − cos(15°) = 3.4 % of the bore radius inside
it).  A ``bolt`` is a cylinder (the shank) and a convex hexagonal prism (the
head); a ``box`` is a box, a ``cylinder`` a cylinder.  A ``mesh`` body
collides as its convex hull (MuJoCo's own convexification): exact for
convex parts, an approximation for concave ones.  Masses come from the
entry's ``density`` over the solid volume.  Friction 0.5 for every contact.
"""

from __future__ import annotations

import math

import numpy as np

from seeplan.scenes.meshes import hexagon, shape_mesh
from seeplan.world.shapes import Shape

FRICTION = 0.5
RING_PIECES = 12


def density(shape: Shape) -> float:
    return shape.density


def _outer_radius(shape: Shape, theta: float) -> float:
    """The outer loop's radius at angle ``theta``: a hexagon with a flat
    facing +x (the renderer's), or a circle."""
    w = shape.width / 1000
    if shape.body.kind == "hex_prism":
        rel = (theta + math.pi / 6) % (math.pi / 3) - math.pi / 6
        return (w / 2) / math.cos(rel)
    return w / 2


def _prism(loop: np.ndarray, z0: float, z1: float) -> np.ndarray:
    return np.vstack([np.column_stack([loop, np.full(len(loop), z)]) for z in (z0, z1)])


def ring_pieces(shape: Shape) -> list[np.ndarray]:
    """The convex prisms (vertices, metres) whose union is a nut or tube ring."""
    bore = shape.body.inner_diameter / 2000  # type: ignore[operator]
    length = shape.length / 1000
    step = 2 * math.pi / RING_PIECES
    corners = [math.pi / 6 + k * math.pi / 3 for k in range(6)] if shape.body.kind == "hex_prism" else []
    pieces = []
    for k in range(RING_PIECES):
        a0, a1 = k * step, (k + 1) * step
        angles = [a0] + sorted(c for c in corners if a0 < c < a1) + [a1]
        outer = [(_outer_radius(shape, a) * math.cos(a), _outer_radius(shape, a) * math.sin(a)) for a in angles]
        inner = [(bore * math.cos(a1), bore * math.sin(a1)), (bore * math.cos(a0), bore * math.sin(a0))]
        pieces.append(_prism(np.array(outer + inner), 0.0, length))
    return pieces


def _fmt(v) -> str:
    return " ".join(f"{x:.6g}" for x in np.ravel(v))


def geoms(shape: Shape, prefix: str) -> tuple[list[str], list[str]]:
    """(mesh assets, geoms) of one body, as MJCF elements, in the object's frame."""
    rho = density(shape)
    common = f'density="{rho}" friction="{FRICTION} 0.005 0.0001"'
    L, W = shape.length / 1000, shape.width / 1000
    kind = shape.body.kind
    if kind == "bolt":
        head_h = shape.body.head_height / 1000  # type: ignore[operator]
        head = _prism(hexagon(W), L - head_h, L)
        shank = L - head_h
        assets = [f'<mesh name="{prefix}_head" vertex="{_fmt(head)}"/>']
        body = [f'<geom type="cylinder" size="{shape.body.shank_diameter / 2000} {shank / 2}" pos="0 0 {shank / 2}"'  # type: ignore[operator]
                f' {common}/>', f'<geom type="mesh" mesh="{prefix}_head" {common}/>']
        return assets, body
    if kind in ("hex_prism", "tube") and shape.body.inner_diameter is not None:
        pieces = ring_pieces(shape)
        assets = [f'<mesh name="{prefix}_p{k}" vertex="{_fmt(p)}"/>' for k, p in enumerate(pieces)]
        body = [f'<geom type="mesh" mesh="{prefix}_p{k}" {common}/>' for k in range(len(pieces))]
        return assets, body
    if kind == "hex_prism":
        return ([f'<mesh name="{prefix}_hex" vertex="{_fmt(_prism(hexagon(W), 0.0, L))}"/>'],
                [f'<geom type="mesh" mesh="{prefix}_hex" {common}/>'])
    if kind == "cylinder":
        return [], [f'<geom type="cylinder" size="{W / 2} {L / 2}" pos="0 0 {L / 2}" {common}/>']
    if kind == "mesh":
        v = np.asarray(shape_mesh(shape).vertices)
        return [f'<mesh name="{prefix}_m" vertex="{_fmt(v)}"/>'], [f'<geom type="mesh" mesh="{prefix}_m" {common}/>']
    return [], [f'<geom type="box" size="{W / 2} {shape.depth / 2000} {L / 2}" pos="0 0 {L / 2}" {common}/>']


def _quat(rot: np.ndarray) -> str:
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(rot).as_quat()
    return _fmt([w, x, y, z])


def scene_xml(bodies: list[tuple[str, Shape, np.ndarray]], timestep: float = 0.001, extra: str = "") -> str:
    """A world with a table plane and free bodies (name, shape, 4×4 pose of its own frame), and
    ``extra`` bodies (MJCF, such as the hand: :mod:`seeplan.physics.gripper`)."""
    assets, parts = [], []
    for name, shape, pose in bodies:
        a, g = geoms(shape, name)
        assets += a
        parts.append(f'<body name="{name}" pos="{_fmt(pose[:3, 3])}" quat="{_quat(pose[:3, :3])}">'
                     f'<freejoint/>{"".join(g)}</body>')
    return (f'<mujoco><option timestep="{timestep}" integrator="implicitfast"/>'
            f'<asset>{"".join(assets)}</asset><worldbody>'
            f'<geom name="table" type="plane" size="2 2 0.1" friction="{FRICTION} 0.005 0.0001"/>'
            f'{"".join(parts)}{extra}</worldbody></mujoco>')


def build(bodies: list[tuple[str, Shape, np.ndarray]], extra: str = ""):
    """The compiled model and fresh data."""
    import mujoco  # lazy: MuJoCo is the optional physics extra

    model = mujoco.MjModel.from_xml_string(scene_xml(bodies, extra=extra))
    return model, mujoco.MjData(model)
