"""The picture of an episode: one column per look, the camera's frame
above and the state seen below (top-down), the move that led to it
highlighted; a look that did not show what the plan predicted is framed in
orange with what happened and the replan, and the end is said in the title."""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from seeplan.endtoend.record import Episode  # noqa: E402
from seeplan.endtoend.storyboard import GOAL, INFEASIBLE, REASON, _panel, goal_text  # noqa: E402
from seeplan.files import save_figure  # noqa: E402
from seeplan.wording import counted  # noqa: E402
from seeplan.world.shapes import Orientation  # noqa: E402
from seeplan.world.state import State  # noqa: E402

MAX_PANELS = 14  # beyond this, the first and the last looks


def _state(d: dict | None) -> State | None:
    if not d:
        return None
    return State.of({o: v["at"] for o, v in d.items()}, {o: Orientation(v["orientation"]) for o, v in d.items()})


def _caption(step) -> str:
    bits = []
    if step.event:
        bits.append(step.event)
    if step.matched is False:
        bits.append("not as predicted")
    elif step.matched and step.truth is not None and step.predicted is not None and step.truth != step.predicted:
        bits.append("seen as predicted, not so in the simulator")
    if step.again:
        bits.append("the hand came back empty: the move made again")
    if step.replanned:
        bits.append(f"replanned: {counted(len(step.plan), 'move')}" if step.plan is not None else "replanned: none")
    if step.end:
        bits.append(step.end)
    if step.queries:
        bits.append(f"{step.queries} recognition(s)")
    bits += step.look.get("partial", [])[:2] if step.look else []
    return "; ".join(bits)


def episode_board(ep: Episode, out: Path) -> None:
    """Write the storyboard of ``ep`` to ``out`` (PNG)."""
    assert ep.problem is not None
    looks = [k for k, st in enumerate(ep.steps) if k == 0 or st.look]
    if len(looks) > MAX_PANELS:
        looks = looks[: MAX_PANELS // 2] + looks[-MAX_PANELS // 2:]
    n = max(1, len(looks))
    g = ep.problem.grid
    grow = min(2.0, max(1.0, g.cols / 3, g.rows / 5))  # a larger grid: larger panels, so its labels stay apart
    fig, axes = plt.subplots(2, n, figsize=(2.7 * n * grow, 6.0 * grow), dpi=110, squeeze=False,
                             gridspec_kw={"height_ratios": [3, 4]})
    prev: State | None = None
    for col, k in enumerate(looks):
        st = ep.steps[k]
        seen = _state(st.seen) or _state(st.predicted)
        img = ep.frames[min(k, len(ep.frames) - 1)] if ep.frames else None
        top, bottom = axes[0][col], axes[1][col]
        if img is not None:
            top.imshow(img)
        top.set_xticks([])
        top.set_yticks([])
        moved = st.move.split("(")[1].split(",")[0] if st.move else None
        top.set_title("first look" if st.move is None else f"{k}: {st.move}", fontsize=8)
        if seen is not None:
            _panel(bottom, ep.problem, seen, ep.known, "", moved if prev is not None else None, prev)
        bad = st.matched is False or bool(st.event)
        if bad:
            for ax in (top, bottom):
                for side in ax.spines.values():
                    side.set_edgecolor(INFEASIBLE)
                    side.set_linewidth(3)
        bottom.set_xlabel("\n".join(textwrap.wrap(_caption(st), 40)), fontsize=5.5,
                          color=REASON if bad else "#333333")
        prev = seen
    verdict = "SUCCESS" if ep.success else "FAILURE"
    s = ep.settings
    head = (f"{ep.instance}, {s.strategy}, {'closed' if s.closed else 'open'} loop, faults {s.faults.label()}, "
            f"seed {s.seed}: {verdict} — {ep.reason} ({counted(ep.moves, 'move')}, {counted(ep.replans, 'replan')}, "
            f"{counted(ep.queries, 'query', 'queries')}, {counted(ep.looks, 'look')})")
    fig.suptitle("\n".join(textwrap.wrap(head, 34 * n)), fontsize=9, color=GOAL if ep.success else REASON)
    legend = (f"{goal_text(ep.problem)} (green dotted cells). Top: the Kinect frame of each look; bottom: the "
              "state seen, from above (robot at the bottom; a stack drawn from the side, bottom to top; '?': "
              "shape not known); red: the object moved; orange: a look that did not show what the plan "
              "predicted, and what happened")
    fig.text(0.5, 0.01, "\n".join(textwrap.wrap(legend, 45 * n)), ha="center", fontsize=6.5, color="#555555")
    fig.tight_layout(rect=(0, 0.05 if n < 3 else 0.03, 1, 0.91))
    save_figure(fig, out)
    plt.close(fig)
