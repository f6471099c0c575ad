"""Pictures and words for the physics results: the n × n agreement
matrix, each disagreement explained, and the replay frames."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from seeplan.files import save_figure  # noqa: E402
from seeplan.physics.table import PairResult, items  # noqa: E402
from seeplan.world.catalogue import Catalogue  # noqa: E402
from seeplan.world.geometry import DEFAULT_THRESHOLDS, stack_verdict  # noqa: E402
from seeplan.world.shapes import Orientation  # noqa: E402

SHORT = {"bolt_m20_100": "bolt", "nut_m20": "M20", "nut_m30": "M30", "aluprofil_f20_100_gray": "F20g",
         "aluprofil_f20_100_black": "F20b", "aluprofil_s40_100_gray": "S40g",
         "aluprofil_s40_100_black": "S40b", "tube_r20": "tube"}
ORI = {"vert": "v", "horiz_x": "x", "horiz_y": "y"}


def label(shape: str, r: str) -> str:
    return f"{SHORT.get(shape, shape)} {ORI[r]}"


def why(r: PairResult, catalogue: Catalogue) -> str:
    """Which way a disagreement goes, and why the rule (or the model) gets it wrong."""
    u, lo = catalogue.shape(r.upper), catalogue.shape(r.lower)
    ru, rl = Orientation(r.upper_orientation), Orientation(r.lower_orientation)
    th = DEFAULT_THRESHOLDS
    v = stack_verdict(u, ru, lo, rl, th)
    ux, uy = v.upper_footprint
    if r.rule and not r.physics:
        bore = lo.body.inner_diameter or 0
        standing_bolt = u.body.kind == "bolt" and ru is Orientation.VERT
        shank = u.body.shank_diameter or 0
        face = f"Ø{shank:.0f} mm shank end" if standing_bolt else f"{ux:g}×{uy:g} mm footprint"
        width = shank if standing_bolt else max(ux, uy)
        if rl is Orientation.VERT and bore and width < bore * 1.05:
            cause = (f"its {face} fits the {bore:.1f} mm bore of the {lo.name} and sinks into the hole; "
                     "the rule takes the top as solid")
        else:
            cause = (f"overlap {v.overlap:.2f} and tipping angle pass, yet it moves up to "
                     f"{r.max_displacement_mm:.0f} mm: it rolls or slides off a top the rule takes as flat")
        return f"rule stable, physics falls ({r.trials_stable}/{r.trials} trials stay): {cause}"
    if v.cause == "no_top":
        if lo.body.kind == "bolt":
            cause = f"a standing bolt's hex head is a flat {lo.width:g} mm top; the rule says bolts offer none"
        elif lo.body.kind == "hex_prism":
            cause = "a hex nut on its edge has a flat on top; the rule lets a nut carry only when standing"
        else:
            cause = f"the rule says a {lo.name} {rl} offers no top, but the centred weight balances on it"
    elif v.cause == "no_contact":
        cause = (f"a lying {u.name} rests on hex flats (a hexagon does not roll); the rule treats every "
                 "round shape lying as rolling" if u.body.kind == "hex_prism" else
                 f"the lying {u.name} is released at rest and centred, and nothing pushes it to roll")
    elif v.cause == "overlap":
        cause = (f"overlap {v.overlap:.2f} < {th.min_overlap}, but the weight is centred over the support and "
                 "without a push nothing tips it: the overlap threshold is a safety margin")
    else:
        cause = "the tipping angle is under the rule's limit, yet the centred object does not tip"
    return f"rule unstable, physics stays ({r.trials_stable}/{r.trials} trials stood): {cause}"


def summary(results: list[PairResult], catalogue: Catalogue) -> str:
    agree = sum(r.agrees for r in results)
    lines = [f"rule and physics agree on {agree} of {len(results)} pairs ({agree / len(results):.1%})"]
    for r in results:
        if not r.agrees:
            lines.append(f"- {r.upper} {r.upper_orientation} on {r.lower} {r.lower_orientation}: {why(r, catalogue)}")
    return "\n".join(lines)


def matrix_png(results: list[PairResult], path: Path, catalogue: Catalogue) -> None:
    """Rows: the upper; columns: the lower.  Green: both stable; grey: both
    unstable; red: the rule says stable, physics falls; orange: the rule
    says unstable, physics stays; disagreements marked with ✕."""
    keys = [(u.name, ru.value) for u, ru in items(catalogue)]  # the uppers (and lowers), in order
    n = len(keys)
    index = {k: i for i, k in enumerate(keys)}
    img = np.zeros((n, n, 3))
    colours = {(True, True): (0.55, 0.8, 0.55), (False, False): (0.85, 0.85, 0.85),
               (True, False): (0.9, 0.3, 0.3), (False, True): (1.0, 0.65, 0.2)}
    for r in results:
        i, j = index[(r.upper, r.upper_orientation)], index[(r.lower, r.lower_orientation)]
        img[i, j] = colours[(r.rule, r.physics)]
    fig, ax = plt.subplots(figsize=(11, 10), dpi=110)
    ax.imshow(img, interpolation="nearest")
    for r in results:
        if not r.agrees:
            i, j = index[(r.upper, r.upper_orientation)], index[(r.lower, r.lower_orientation)]
            ax.text(j, i, "✕", ha="center", va="center", fontsize=7, color="black")
    names = [label(*k) for k in keys]
    ax.set_xticks(range(n), names, rotation=90, fontsize=7)
    ax.set_yticks(range(n), names, fontsize=7)
    ax.set_xlabel("lower (shape, orientation)")
    ax.set_ylabel("upper (shape, orientation)")
    agree = sum(r.agrees for r in results)
    ax.set_title(f"stability rule against MuJoCo: {agree}/{len(results)} pairs agree\n"
                 "green both stable · grey both unstable · red rule stable, physics falls · "
                 "orange rule unstable, physics stays · ✕ disagreement", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _outline(shape, pose: np.ndarray) -> np.ndarray:
    """The footprint rectangle of a posed object, seen from above (table xy, m)."""
    L, W, D = shape.length / 1000, shape.width / 1000, shape.depth / 1000
    corners = np.array([[sx * W / 2, sy * D / 2, z] for z in (0, L) for sx in (-1, 1) for sy in (-1, 1)])
    pts = (pose[:3, :3] @ corners.T).T + pose[:3, 3]
    from scipy.spatial import ConvexHull

    hull = ConvexHull(pts[:, :2])
    return pts[hull.vertices, :2]


def frames_png(inst, replay, out: Path) -> list[Path]:
    """One top-down drawing of the simulated poses per step, and a strip of all."""
    shapes, grid = inst.shapes, inst.problem.grid
    out.mkdir(parents=True, exist_ok=True)
    states = [("initial", replay.initial, [])] + [(f"{s.t}: {s.move}", s.poses, s.fell) for s in replay.steps]
    fig_all, axes = plt.subplots(1, len(states), figsize=(2.6 * len(states), 3.6), dpi=100, squeeze=False)
    written = []
    for k, (title, poses, fell) in enumerate(states):
        fig, ax = plt.subplots(figsize=(3.2, 4.2), dpi=100)
        for a in (ax, axes[0][k]):
            _draw(a, grid, shapes, poses, fell, title)
        fig.tight_layout()
        path = out / f"step{k:02d}.png"
        save_figure(fig, path)
        plt.close(fig)
        written.append(path)
    fig_all.suptitle(f"{inst.name}: simulated, {'matches the plan' if replay.matches else 'does NOT match'}"
                     " (red: fell or not where the plan says)", fontsize=9)
    fig_all.tight_layout()
    strip = out / "strip.png"
    save_figure(fig_all, strip)
    plt.close(fig_all)
    return written + [strip]


def _draw(ax, grid, shapes, poses, fell, title) -> None:
    p = grid.pitch
    for c in grid.cells:
        ax.add_patch(plt.Rectangle(((c.y - 0.5) * p, (c.x - 0.5) * p), p, p, fill=False, lw=0.4, ec="#bbbbbb"))
    for o in sorted(poses, key=lambda o: poses[o][2, 3]):
        xy = _outline(shapes[o], poses[o])[:, ::-1]  # columns left-right, rows up
        ax.add_patch(Polygon(xy, closed=True, fc="#e6194b" if o in fell else "#4363d8", alpha=0.55, ec="black",
                             lw=0.6))
        ax.text(*xy.mean(axis=0), o, fontsize=6, ha="center", va="center")
    ax.set_xlim((grid.cols - 0.5) * p, -0.5 * p)  # column 0 on the right, as the robot sees it
    ax.set_ylim(-0.5 * p, (grid.rows - 0.5) * p)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=7)
