"""Pictures of a plan: a top-down storyboard of the grid, one panel per step,
and the rendered scene after the plan from the camera's view."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Polygon, Rectangle  # noqa: E402

from seeplan.planning.validate import final_state  # noqa: E402
from seeplan.scenes.meshes import material_of  # noqa: E402
from seeplan.world.shapes import Orientation, Shape  # noqa: E402
from seeplan.world.state import State  # noqa: E402
from seeplan.world.task import Instance, Plan, Problem  # noqa: E402

HIGHLIGHT = "#e6194b"


def _xy(p: Problem, cell: str) -> tuple[float, float]:
    """Figure coordinates of a cell centre: the robot at the bottom, y to the left."""
    c = p.grid.cell(cell)
    return (-c.y * p.grid.pitch, c.x * p.grid.pitch)  # type: ignore[union-attr]


def _footprint(shape: Shape | None, r: Orientation) -> tuple[float, float]:
    """(figure width, figure height) in metres: table y across, table x up."""
    if shape is None:
        return (0.03, 0.03)
    fx, fy = shape.footprint(r)
    return (fy / 1000, fx / 1000)


def _draw_object(ax, p: Problem, s: State, obj: str, shapes: dict[str, Shape], level: int, moved: bool,
                 moved_any=lambda stack: False):
    cx, cy = _xy(p, s.table_cell(obj))
    cx, cy = cx + 0.012 * level, cy + 0.012 * level  # stacked objects drawn offset up-right
    shape = shapes.get(obj)
    r = s.ori_is[obj]
    w, h = _footprint(shape, r)
    colour = material_of(shape).rgb if shape else (0.85, 0.85, 0.85)
    edge = HIGHLIGHT if moved else "black"
    lw = 2.5 if moved else 0.8
    if shape is not None and r is Orientation.VERT and shape.round:
        ax.add_patch(Polygon(_hexagon(cx, cy, w / 2), closed=True, facecolor=colour, edgecolor=edge,
                             lw=lw, zorder=3 + level))
    else:
        ax.add_patch(Rectangle((cx - w / 2, cy - h / 2), w, h, facecolor=colour, edgecolor=edge,
                               lw=lw, ls="-" if shape else "--", zorder=3 + level))
    if level == 0:  # one label per stack, top object first
        stack = [obj]
        while s.on(stack[-1]) is not None:
            stack.append(s.on(stack[-1]))  # type: ignore[arg-type]
        label = " / ".join(o if o in shapes else f"{o} ?" for o in reversed(stack))
        y = cy - max(h, 0.03) / 2 - 0.008
        ax.text(cx, y, label, ha="center", va="top", fontsize=7, zorder=10,
                color=HIGHLIGHT if moved_any(stack) else "black")
    return cx, cy


def _hexagon(cx: float, cy: float, r: float) -> list[tuple[float, float]]:
    import math

    return [(cx + r * math.cos(math.radians(30 + 60 * k)), cy + r * math.sin(math.radians(30 + 60 * k)))
            for k in range(6)]


def _panel(ax, p: Problem, s: State, shapes: dict[str, Shape], title: str, moved: str | None,
           before: State | None) -> None:
    g = p.grid
    for c in g.cells:
        x, y = _xy(p, c.name)
        ax.add_patch(Rectangle((x - g.pitch / 2, y - g.pitch / 2), g.pitch, g.pitch, facecolor="#f3ead9",
                               edgecolor="#b9ab8f", lw=0.8, zorder=1))
        ax.text(x + g.pitch / 2 - 0.004, y - g.pitch / 2 + 0.004, f"{c.x}x{c.y}", fontsize=5,
                color="#8a7d63", ha="right", va="bottom", zorder=2)
    if moved is not None and before is not None:
        dest = s.table_cell(moved)
        x, y = _xy(p, dest)
        ax.add_patch(Rectangle((x - g.pitch / 2, y - g.pitch / 2), g.pitch, g.pitch, fill=False,
                               edgecolor=HIGHLIGHT, lw=2, ls="--", zorder=2))
    order = sorted(s.objects, key=lambda o: (len(s.supports(o)), o))
    centres = {}
    for o in order:
        centres[o] = _draw_object(ax, p, s, o, shapes, len(s.supports(o)) - 1, o == moved,
                                  lambda stack: moved in stack)
    if moved is not None and before is not None:
        x0, y0 = _xy(p, before.table_cell(moved))
        ax.add_patch(FancyArrowPatch((x0, y0), centres[moved], arrowstyle="-|>", mutation_scale=12,
                                     color=HIGHLIGHT, lw=1.5, zorder=20))
    ax.set_xlim(-(g.cols - 0.5) * g.pitch - 0.01, 0.5 * g.pitch + 0.01)
    ax.set_ylim(-0.5 * g.pitch - 0.03, (g.rows - 0.5) * g.pitch + 0.01)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=8)


INFEASIBLE = "#f58231"


def storyboard(p: Problem, plan: Plan, shapes: dict[str, Shape], out: Path, heading: str = "",
               why: tuple[dict, ...] = ()) -> None:
    """One top-down panel per step; the moved object and its destination
    highlighted; the steps of an infeasible plan that fail (``why``) framed
    in orange, with the reason under them."""
    import textwrap

    n = len(plan) + 1
    fig, axes = plt.subplots(1, n, figsize=(2.6 * n, 3.9 + (0.6 if why else 0)), dpi=120, squeeze=False)
    failing = {}  # type: ignore[var-annotated]
    for w in why:
        failing.setdefault(w["step"], w["reason"])
    s = p.init
    _panel(axes[0][0], p, s, shapes, "initial state", None, None)
    for t, m in enumerate(plan.moves):
        before = s
        s = s.moved(m.obj, m.to, m.orientation)
        ax = axes[0][t + 1]
        _panel(ax, p, s, shapes, f"{t}: {m}" + (" — INFEASIBLE" if t in failing else ""), m.obj, before)
        if t in failing:
            for side in ax.spines.values():
                side.set_edgecolor(INFEASIBLE)
                side.set_linewidth(3)
            ax.title.set_color(INFEASIBLE)
            ax.set_xlabel("\n".join(textwrap.wrap(failing[t], 44)), fontsize=5.5, color=INFEASIBLE)
    width = 30 * n  # characters that fit across the figure
    title = heading or f"{p.name}: {len(plan)}-step plan (robot at the bottom right)"
    fig.suptitle("\n".join(textwrap.wrap(title, width)), fontsize=9)
    legend = ("seen from above: the robot's side at the bottom, column 0 on the right; red: the moved object "
              "and its destination; dashed '?': shape never looked at"
              + ("; orange: a step that fails, and why" if why else ""))
    fig.text(0.5, 0.01, "\n".join(textwrap.wrap(legend, int(width * 1.4))), ha="center", fontsize=7,
             color="#555555")
    fig.tight_layout(rect=(0, 0.09 if n < 4 else 0.04, 1, 0.92 if n < 4 else 0.95))
    fig.savefig(out, metadata={"Software": None})
    plt.close(fig)


def final_picture(p: Problem, plan: Plan, shapes: dict[str, Shape], out: Path, seed: int = 0) -> None:
    """The rendered scene after the plan, from the camera's view, grid drawn."""
    from seeplan.scenes.folder import grid_overlay  # lazy: the renderer loads Open3D
    from seeplan.scenes.scene import render_state  # (the same)

    state = final_state(p, plan)
    frame, camera, _ = render_state(Instance(p, shapes), state, seed=seed)
    grid_overlay(frame.color, camera, p.grid).save(out)
