"""Pictures of a plan: a top-down storyboard of the grid, one panel per step,
and the rendered scene after the plan from the camera's view."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Polygon, Rectangle  # noqa: E402

from seeplan.files import save_figure, save_image  # noqa: E402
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


GOAL = "#2e8b57"
LABEL_BOX = {"boxstyle": "round,pad=0.15", "facecolor": "white", "edgecolor": "none", "alpha": 0.85}


def _label(obj: str, shapes: dict[str, Shape]) -> str:
    return obj if obj in shapes else f"{obj} ?"


def _draw_single(ax, p: Problem, s: State, obj: str, shapes: dict[str, Shape], moved: bool) -> tuple[float, float]:
    """One object alone on its cell, from above, its name under it."""
    cx, cy = _xy(p, s.table_cell(obj))
    shape = shapes.get(obj)
    r = s.ori_is[obj]
    w, h = _footprint(shape, r)
    colour = material_of(shape).rgb if shape else (0.85, 0.85, 0.85)
    edge, lw = (HIGHLIGHT, 2.5) if moved else ("black", 0.8)
    if shape is not None and r is Orientation.VERT and shape.round:
        ax.add_patch(Polygon(_hexagon(cx, cy, w / 2), closed=True, facecolor=colour, edgecolor=edge, lw=lw, zorder=3))
    else:
        ax.add_patch(Rectangle((cx - w / 2, cy - h / 2), w, h, facecolor=colour, edgecolor=edge, lw=lw,
                               ls="-" if shape else "--", zorder=3))
    low = cy - p.grid.pitch / 2 + 0.006
    ax.text(cx, max(low, cy - max(h, 0.03) / 2 - 0.004), _label(obj, shapes), ha="center", va="top", fontsize=6.5,
            zorder=25, color=HIGHLIGHT if moved else "black", bbox=LABEL_BOX)
    return cx, cy


def _draw_tower(ax, p: Problem, cell: str, stack: list[str], shapes: dict[str, Shape],
                moved: str | None) -> dict[str, tuple[float, float]]:
    """A stack on one cell, seen from the side: one bar per object, bottom to top, each named
    inside its bar (a tower reads as a tower; no label can overprint another)."""
    cx, cy = _xy(p, cell)
    pitch = p.grid.pitch
    bar_h = min(0.8 * pitch / len(stack), 0.024)
    bar_w = 0.86 * pitch
    bottom = cy - len(stack) * bar_h / 2
    centres = {}
    for k, obj in enumerate(stack):
        shape = shapes.get(obj)
        colour = material_of(shape).rgb if shape else (0.85, 0.85, 0.85)
        y = bottom + k * bar_h
        edge, lw = (HIGHLIGHT, 2.2) if obj == moved else ("black", 0.8)
        ax.add_patch(Rectangle((cx - bar_w / 2, y), bar_w, bar_h, facecolor=colour, edgecolor=edge, lw=lw,
                               ls="-" if shape else "--", zorder=4 + k))
        dark = sum(colour[:3]) / 3 < 0.45
        ax.text(cx, y + bar_h / 2, _label(obj, shapes), ha="center", va="center", fontsize=_fitting(ax, bar_h, bar_w,
                _label(obj, shapes)), zorder=10 + k, color="white" if dark else "black",
                fontweight="bold" if obj == moved else "normal")
        centres[obj] = (cx, y + bar_h / 2)
    ax.plot([cx - bar_w / 2 - 0.004, cx + bar_w / 2 + 0.004], [bottom, bottom], color="#5a4d33", lw=1.5, zorder=4)
    return centres


def _fitting(ax, height: float, width: float, text: str) -> float:
    """A font size (points, at most 6) at which ``text`` fits a bar ``height`` by ``width`` metres
    on ``ax``: a tall tower on a large grid gets small print, never print over its neighbours."""
    fig = ax.figure
    box = ax.get_position()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    per_m = 72 * min(box.width * fig.get_figwidth() / max(1e-9, abs(x1 - x0)),  # points per metre, as drawn
                     box.height * fig.get_figheight() / max(1e-9, abs(y1 - y0)))
    return max(2.5, min(6.0, 0.8 * height * per_m, 1.6 * width * per_m / max(1, len(text))))


def _hexagon(cx: float, cy: float, r: float) -> list[tuple[float, float]]:
    import math

    return [(cx + r * math.cos(math.radians(30 + 60 * k)), cy + r * math.sin(math.radians(30 + 60 * k)))
            for k in range(6)]


def _goal_cells(p: Problem) -> set[str]:
    """The cells the goal names (under a stack, or as a place)."""
    names = {c.name for c in p.grid.cells}
    return {loc for loc, _ in p.goal.below if loc in names} | {loc for _, loc in p.goal.at if loc in names}


def goal_text(p: Problem) -> str:
    """The goal in words: ``goal: loc_0x0 under obj1, obj2, obj3; obj1 vert``."""
    under: dict[str, list[str]] = {}
    for loc, o in p.goal.below:
        under.setdefault(loc, []).append(o)
    bits = [f"{loc} under {', '.join(os)}" for loc, os in under.items()]
    bits += [f"{o} at {loc}" for o, loc in p.goal.at] + [f"{o} {r}" for o, r in p.goal.orientation]
    return "goal: " + "; ".join(bits) if bits else "goal: none"


def _panel(ax, p: Problem, s: State, shapes: dict[str, Shape], title: str, moved: str | None,
           before: State | None) -> None:
    g = p.grid
    goal = _goal_cells(p)
    ax.set_xlim(-(g.cols - 0.5) * g.pitch - 0.01, 0.5 * g.pitch + 0.01)  # first: labels are sized by the scale
    ax.set_ylim(-0.5 * g.pitch - 0.03, (g.rows - 0.5) * g.pitch + 0.01)
    ax.set_aspect("equal")
    for c in g.cells:
        x, y = _xy(p, c.name)
        ax.add_patch(Rectangle((x - g.pitch / 2, y - g.pitch / 2), g.pitch, g.pitch, facecolor="#f3ead9",
                               edgecolor="#b9ab8f", lw=0.8, zorder=1))
        ax.text(x - g.pitch / 2 + 0.004, y + g.pitch / 2 - 0.004, f"{c.x}x{c.y}", fontsize=5,
                color="#8a7d63", ha="left", va="top", zorder=2)
        if c.name in goal:
            ax.add_patch(Rectangle((x - g.pitch / 2 + 0.003, y - g.pitch / 2 + 0.003), g.pitch - 0.006,
                                   g.pitch - 0.006, fill=False, edgecolor=GOAL, lw=1.6, ls=(0, (1, 1)), zorder=2))
    if moved is not None and before is not None:
        x, y = _xy(p, s.table_cell(moved))
        ax.add_patch(Rectangle((x - g.pitch / 2, y - g.pitch / 2), g.pitch, g.pitch, fill=False,
                               edgecolor=HIGHLIGHT, lw=2, ls="--", zorder=2))
    stacks: dict[str, list[str]] = {}
    for o in sorted(s.objects, key=lambda o: (len(s.supports(o)), o)):  # bottom to top
        stacks.setdefault(s.table_cell(o), []).append(o)
    centres: dict[str, tuple[float, float]] = {}
    for cell, stack in sorted(stacks.items()):
        if len(stack) == 1:
            centres[stack[0]] = _draw_single(ax, p, s, stack[0], shapes, stack[0] == moved)
        else:
            centres.update(_draw_tower(ax, p, cell, stack, shapes, moved))
    if moved is not None and before is not None:
        x0, y0 = _xy(p, before.table_cell(moved))
        ax.add_patch(FancyArrowPatch((x0, y0), centres[moved], arrowstyle="-|>", mutation_scale=12,
                                     color=HIGHLIGHT, lw=1.5, alpha=0.8, zorder=20))
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=8)


INFEASIBLE = "#f58231"  # the frame of a step that fails
REASON = "#8c3b00"  # its reason, dark enough to read beside the frame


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
            ax.set_xlabel("\n".join(textwrap.wrap(failing[t], 44)), fontsize=5.5, color=REASON)
    width = 30 * n  # characters that fit across the figure
    title = heading or f"{p.name}: {len(plan)}-step plan (robot at the bottom right)"
    fig.suptitle("\n".join(textwrap.wrap(title, width)), fontsize=9)
    if p.goal.holds(s):
        axes[0][-1].set_title(axes[0][-1].get_title() + "\ngoal holds", fontsize=8, color=GOAL)
    legend = (f"{goal_text(p)} (green dotted cells). Seen from above: the robot's side at the bottom, column 0 "
              "on the right; a stack is drawn from the side, bottom to top; red: the moved object and its "
              "destination; dashed '?': shape never looked at"
              + ("; orange: a step that fails, and why" if why else ""))
    fig.text(0.5, 0.01, "\n".join(textwrap.wrap(legend, int(width * 1.4))), ha="center", fontsize=7,
             color="#555555")
    fig.tight_layout(rect=(0, 0.09 if n < 4 else 0.04, 1, 0.92 if n < 4 else 0.95))
    save_figure(fig, out)
    plt.close(fig)


def final_picture(p: Problem, plan: Plan, shapes: dict[str, Shape], out: Path, seed: int = 0) -> None:
    """The rendered scene after the plan, from the camera's view, grid drawn."""
    from seeplan.scenes.folder import grid_overlay  # lazy: the renderer loads Open3D
    from seeplan.scenes.scene import render_state  # (the same)

    state = final_state(p, plan)
    frame, camera, _ = render_state(Instance(p, shapes), state, seed=seed)
    save_image(grid_overlay(frame.color, camera, p.grid), out)
