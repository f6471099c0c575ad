"""`seeplan catalogue show`: the shapes, and what the rules derive from them."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from seeplan.cli import layout
from seeplan.cli.common import JsonOption, _catalogue, _output_file, app
from seeplan.cli.guard import emit_json
from seeplan.files import save_figure  # noqa: E402

catalogue_app = typer.Typer(cls=layout.Group, no_args_is_help=True, help="The shape catalogue.")
app.add_typer(catalogue_app, name="catalogue")


@catalogue_app.command("show")
def show(
    file: Annotated[Path | None, typer.Argument(help="a catalogue YAML file (default: the packaged one)")] = None,
    image: Annotated[Path | None, typer.Option(help="write a picture of every shape here (PNG)")] = None,
    as_json: JsonOption = False,
) -> None:
    """Each shape with its derived facts and what it carries.

    When it offers a top, whether it rolls lying, whether it blocks a reach standing or lying;
    and what it carries under each stability relation (the rule; physics when measured).

    \b
    Examples:
      seeplan catalogue show
      seeplan catalogue show my_objects.yaml --image shapes.png"""
    if image is not None:
        _output_file(image, "--image", (".png",))
    cat = _catalogue(file)  # the checks --catalogue makes (meshes included)
    data = _describe(cat)
    if as_json:
        import json

        if image is not None:
            _picture(cat, image)
        emit_json(json.dumps(data, indent=2))
        return
    typer.echo(f"{cat.name} ({cat.source}, {len(cat.specs)} shapes, content {cat.content_hash})")
    for x in data["shapes"]:
        typer.echo(f"{x['name']}: {x['length']:g}×{x['width']:g}×{x['depth']:g} mm, {x['body']}"
                   f"; carries when {', '.join(x['tops']) or 'never'}; {'rolls' if x['rolls'] else 'rests flat'} "
                   f"when lying; blocks a reach when {', '.join(x['blocks']) or 'never'}")
    typer.echo("\nwhat stands on what (upper shape orientations on each lower):")
    for c in data["carries"]:
        on = c["carries"]
        typer.echo(f"  {c['lower']} {c['orientation']} under {c['relation']}: carries {len(on)} of {data['items']}"
                   + (f": {', '.join(on)}" if on and len(on) <= 6 else ""))
    if "physics" not in data["relations"]:
        typer.echo("  physics: not measured for this catalogue yet (seeplan physics table --catalogue FILE)")
    if data["loads"]:
        typer.echo("\nwhat each part bears (parts above it, measured in towers in MuJoCo; a support: a shape lying one way):")
        for b in data["loads"]:
            n = sum(b["on_parts"].values())
            on = ", ".join(f"{_load(k)} on {c}" for k, c in b["on_parts"].items())
            typer.echo(f"  {b['lower']} {b['orientation']}: on the table, {_load(b['on_table'])}"
                       + (f"; on the {n} supports it stands on, {on}" if n else ""))
    h = data["hand"]
    typer.echo(f"\nthe hand ({h['name']}): palm {_mm(h['palm_mm'])}, fingers {_mm(h['finger_mm'])}, jaws open to "
               f"{h['max_opening_mm']:g} mm, forearm Ø{2 * h['forearm_radius_mm']:g} mm; it reaches down a "
               f"{h['approach_deg']:g}° line from the robot's side, from {h['standoff_mm']:g} mm back, the last "
               f"{h['descent_mm']:g} mm straight down, at {h['speed_mm_s']:g} mm/s")
    typer.echo("grasps (jaw centre above the support; jaws closing laterally or along the approach; opening):")
    for g in data["grasps"]:
        typer.echo(f"  {g['shape']} {g['orientation']}: {g['height_mm']:g} mm, "
                   f"{'lateral' if g['yaw_deg'] == 0 else 'along the approach'}, {g['opening_mm']:g} mm")
    if image is not None:
        _picture(cat, image)
        typer.echo(f"wrote {image}", err=True)


def _mm(xyz: list[float]) -> str:
    return "×".join(f"{x:g}" for x in xyz) + " mm"


def _describe(cat) -> dict:
    """The catalogue's shapes with their derived facts, and per shape and
    orientation the (shape, orientation)s that stand on it under each relation."""
    from seeplan.physics.table import (  # lazy: a command loads its machinery only when it runs
        cache_path,
        load,
    )
    from seeplan.world.geometry import DEFAULT_THRESHOLDS, Thresholds, blocks, stable
    from seeplan.world.shapes import Orientation
    from seeplan.world.stability import RULE, packaged_relation, parse_relation

    shapes = [{"name": name, "length": shape.length, "width": shape.width, "depth": shape.depth,
               "body": cat.specs[name].body.primitive or "mesh",
               "tops": [r.value for r in Orientation if shape.offers_top(r)], "rolls": bool(shape.round),
               "blocks": [r.value for r in Orientation if blocks(shape, r, DEFAULT_THRESHOLDS)]}
              for name, shape in cat.shapes.items()]
    physics = packaged_relation(cat)
    if physics is None and load(cat) is not None:
        physics = parse_relation(cache_path(cat).read_text(encoding="utf-8"), "physics", cat, name="physics")
    relations = [RULE] + ([physics] if physics is not None else [])
    items = [(s, r) for s in cat.shapes.values() for r in Orientation]
    carries = [{"lower": lo.name, "orientation": rl.value, "relation": rel.name,
                "carries": [f"{u.name} {ru.value}" for u, ru in items
                            if stable(u, ru, lo, rl, Thresholds(stability=rel))]}
               for lo, rl in items for rel in relations]
    from seeplan.world.hand import grasp, packaged_hand

    hand = packaged_hand()
    grasps = [grasp(hand, shape, r).to_json() for shape in cat.shapes.values() for r in Orientation]
    return {"name": cat.name, "source": str(cat.source), "content_hash": cat.content_hash, "shapes": shapes,
            "hand": hand.to_json(), "grasps": grasps,
            "relations": [r.name for r in relations], "items": len(items), "carries": carries,
            "loads": _loads(items, physics) if physics is not None and physics.has_loads else []}


def _load(k: str) -> str:
    return {"any": "any load", "0": "none", "1": "1 part"}.get(k, f"{k} parts")


def _loads(items: list, relation) -> list[dict]:
    """Per shape and orientation: the load it bears on the table, and how many of the supports it
    stands on let it bear each load ('any', or a count of parts), the largest load first."""
    from collections import Counter

    def said(cap: int | None) -> str:
        return "any" if cap is None else f"{cap}"

    out = []
    for lo, rl in items:
        on = Counter(said(relation.bears(lo.name, rl, s.name, rs)) for s, rs in items
                     if relation.stands(lo.name, rl, s.name, rs))
        out.append({"lower": lo.name, "orientation": rl.value, "on_table": said(relation.bears(lo.name, rl, None, None)),
                    "on_parts": dict(sorted(on.items(), key=lambda kv: (0, 0) if kv[0] == "any" else (1, -int(kv[0]))))})
    return out


def _picture(cat, path: Path) -> None:
    """Each shape drawn from the side in its three orientations, to scale, in its colour."""
    import matplotlib  # lazy: a command loads its machinery only when it runs

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: a command loads its machinery only when it runs

    from seeplan.world.shapes import Orientation

    n = len(cat.specs)
    fig, axes = plt.subplots(n, 3, figsize=(6, 1.3 * n), dpi=100, squeeze=False)
    span = max(max(s.length, s.width, s.depth) for s in cat.shapes.values())
    for i, (name, shape) in enumerate(cat.shapes.items()):
        colour = [c / 255 for c in cat.specs[name].color]
        for j, r in enumerate(Orientation):
            ax = axes[i][j]
            w, h = shape.footprint(r)[0], shape.height(r)
            ax.add_patch(plt.Rectangle((-w / 2, 0), w, h, fc=colour, ec="black", lw=0.6))
            ax.set_xlim(-span / 2 - 5, span / 2 + 5)
            ax.set_ylim(0, span + 5)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{name} {r.value}" if j == 0 else r.value, fontsize=6)
    fig.suptitle(f"{cat.name}: side views (x to the right), to scale", fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
