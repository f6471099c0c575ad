"""Pictures and words for the measured reach relation: per side, the
neighbour × target matrix of what blocks, against the paper's rule."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from seeplan.files import save_figure  # noqa: E402
from seeplan.physics.reach import ReachResult, items  # noqa: E402
from seeplan.physics.report import label  # noqa: E402
from seeplan.world.catalogue import Catalogue  # noqa: E402
from seeplan.world.reach import FRONTS, LEVEL_WORDS, SIDES  # noqa: E402


def summary(results: list[ReachResult], min_share: float) -> str:
    """Per level and side: how many reaches the neighbour blocks, and, in front on the table,
    against the rule."""
    lines = []
    for (level, side), rows in _by_level(results).items():
        if level:
            blocked = [r for r in rows if not r.clear(min_share)]
            lines.append(f"{side}, the neighbour {LEVEL_WORDS[level]} (level {level}): "
                         f"{len(blocked)} of {len(rows)} reaches blocked")
            continue
        blocked = [r for r in rows if not r.clear(min_share)]
        unsimulated = sum(not r.simulated for r in rows)
        lines.append(f"{side}: {len(blocked)} of {len(rows)} reaches blocked"
                     + ("" if blocked else " (this side never matters)")
                     + (f"; {unsimulated} clear unsimulated (the neighbour beside all the hand sweeps)"
                        if unsimulated else ""))
        if side in FRONTS:  # the rule judges a neighbour on the table
            agree = sum(r.rule == (not r.clear(min_share)) for r in rows)
            only_rule = sum(r.rule and r.clear(min_share) for r in rows)
            only_physics = sum(not r.rule and not r.clear(min_share) for r in rows)
            lines.append(f"  the 60 mm rule agrees on {agree} of {len(rows)} ({agree / len(rows):.1%}): "
                         f"{only_rule} the rule blocks that the hand reaches cleanly, "
                         f"{only_physics} the hand touches that the rule allows")
        by = sorted({(r.neighbour, r.neighbour_orientation) for r in blocked})
        for n, rn in by:
            hit = [r for r in blocked if (r.neighbour, r.neighbour_orientation) == (n, rn)]
            lines.append(f"  {n} {rn} blocks {len(hit)} of {sum(1 for r in rows if r.neighbour == n and r.neighbour_orientation == rn)}"
                         " targets")
    return "\n".join(lines)


def _by_level(results: list[ReachResult]) -> dict[tuple[int, str], list[ReachResult]]:
    out: dict[tuple[int, str], list[ReachResult]] = {}
    for r in results:
        out.setdefault((r.level, r.side), []).append(r)
    return {k: out[k] for k in sorted(out, key=lambda k: (k[0], list(SIDES).index(k[1])))}


def matrix_png(results: list[ReachResult], path: Path, catalogue: Catalogue, min_share: float) -> None:
    """One panel per side that matters, the neighbour on the table: rows the neighbour, columns
    the target.  Red: blocked (the rule agrees in front); orange: blocked, the rule allows it;
    blue: clear, the rule blocks it; light: clear."""
    results = [r for r in results if r.level == 0]
    keys = [(s.name, r.value) for s, r in items(catalogue)]
    index = {k: i for i, k in enumerate(keys)}
    sides = [s for s in SIDES if any(r.side == s and not r.clear(min_share) for r in results)] or ["front"]
    n = len(keys)
    fig, axes = plt.subplots(1, len(sides), figsize=(7.5 * len(sides), 7.5), dpi=100, squeeze=False)
    colours = {(True, True): (0.85, 0.25, 0.25), (True, False): (1.0, 0.6, 0.2),
               (False, True): (0.35, 0.55, 0.9), (False, False): (0.93, 0.93, 0.93)}
    for ax, side in zip(axes[0], sides, strict=True):
        img = np.ones((n, n, 3))
        for r in results:
            if r.side == side:
                img[index[(r.neighbour, r.neighbour_orientation)], index[(r.target, r.target_orientation)]] = \
                    colours[(not r.clear(min_share), r.rule)]
        ax.imshow(img, interpolation="nearest")
        names = [label(*k) for k in keys]
        ax.set_xticks(range(n), names, rotation=90, fontsize=6)
        ax.set_yticks(range(n), names, fontsize=6)
        ax.set_xlabel("target (shape, orientation)")
        ax.set_ylabel(f"neighbour, {side} (shape, orientation)")
        ax.set_title(f"{side}: red blocked · orange blocked, rule allows · blue clear, rule blocks", fontsize=8)
    fig.suptitle("the hand's reach in MuJoCo: which neighbour blocks which target", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def levels_png(results: list[ReachResult], path: Path, min_share: float) -> None:
    """Reaches blocked, by side (rows) and the neighbour's level (columns), of all measured there."""
    levels = sorted({r.level for r in results})
    grid = np.zeros((len(SIDES), len(levels)))
    total = np.zeros_like(grid)
    for r in results:
        i, j = list(SIDES).index(r.side), levels.index(r.level)
        total[i, j] += 1
        grid[i, j] += not r.clear(min_share)
    fig, ax = plt.subplots(figsize=(1.6 * len(levels) + 3, 5), dpi=100)
    ax.imshow(grid, cmap="Reds", aspect="auto", vmin=0, vmax=max(1.0, float(grid.max())))
    for i in range(len(SIDES)):
        for j in range(len(levels)):
            dark = grid[i, j] > 0.5 * max(1.0, float(grid.max()))
            ax.text(j, i, f"{int(grid[i, j])}/{int(total[i, j])}", ha="center", va="center", fontsize=7,
                    color="white" if dark else "black")
    ax.set_xticks(range(len(levels)), [f"{k}: {LEVEL_WORDS[k]}" for k in levels], fontsize=7)
    ax.set_yticks(range(len(SIDES)), list(SIDES), fontsize=7)
    ax.set_xlabel("the neighbour's level (what it rests on)")
    ax.set_title("reaches the neighbour blocks, by side and level (blocked / measured)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
