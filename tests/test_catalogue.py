"""Catalogue files: the packaged one is the rules' catalogue; bad files give one line naming the field."""

import pytest
from typer.testing import CliRunner

from seeplan.cli import app
from seeplan.world.catalogue import CatalogueError, load_catalogue, packaged_catalogue, parse_catalogue
from seeplan.world.shapes import Orientation

CATALOGUE = packaged_catalogue().shapes  # the packaged shapes, by name

runner = CliRunner()
GOOD = """name: my-lab
shapes:
  can_330: {length: 115, width: 66, depth: 66, round: true, top: only_vert, body: {primitive: cylinder},
            color: [200, 30, 30]}
  box_50: {length: 50, width: 50, depth: 50, round: false, top: always, body: {primitive: box}, color: [30, 30, 200]}
"""


# The catalogue as it was hard-coded before it became a file: (length, width, depth, round, top).
BEFORE = {
    "bolt_m20_100": (112.5, 30, 30, True, "never"), "nut_m20": (18, 30, 30, True, "only_vert"),
    "nut_m30": (25.6, 46, 46, True, "only_vert"), "aluprofil_f20_100_gray": (100, 20, 20, False, "always"),
    "aluprofil_f20_100_black": (100, 20, 20, False, "always"), "aluprofil_s40_100_gray": (100, 40, 40, False, "always"),
    "aluprofil_s40_100_black": (100, 40, 40, False, "always"), "tube_r20": (45, 30, 30, True, "only_vert"),
}


def test_the_packaged_catalogue_is_the_one_the_rules_had():
    cat = packaged_catalogue()
    assert cat.shapes == CATALOGUE and list(CATALOGUE) == list(BEFORE)
    for name, (length, width, depth, round_, top) in BEFORE.items():
        s = CATALOGUE[name]
        assert (s.length, s.width, s.depth, s.round, s.top.value) == (length, width, depth, round_, top)
    assert cat.specs["nut_m30"].body.primitive == "hex_prism" and cat.specs["nut_m30"].body.inner_diameter == 26.2


def test_a_lab_catalogue_loads(tmp_path):
    f = tmp_path / "lab.yaml"
    f.write_text(GOOD)
    cat = load_catalogue(f)
    assert cat.name == "my-lab" and set(cat.shapes) == {"can_330", "box_50"}
    assert cat.shapes["can_330"].offers_top(Orientation.VERT) and not cat.shapes["can_330"].offers_top(Orientation.HORIZ_X)
    assert cat.content_hash != packaged_catalogue().content_hash


@pytest.mark.parametrize("change, field", [
    (("length: 115", "length: -1"), "shapes.can_330.length"),
    (("length: 115", "length: .inf"), "shapes.can_330.length"),
    (("top: only_vert", "top: sometimes"), "shapes.can_330.top"),
    (("{primitive: cylinder}", "{primitive: cylinder, mesh: can.stl}"), "shapes.can_330.body"),
    (("{primitive: box}", "{primitive: tube}"), "shapes.box_50.body"),
    (("color: [200, 30, 30]", "color: [300, 30, 30]"), "shapes.can_330.color"),
    (("can_330:", "Can:"), "shapes"),
    (("name: my-lab\n", ""), "name"),
])
def test_bad_catalogues_name_the_field(change, field):
    with pytest.raises(CatalogueError) as e:
        parse_catalogue(GOOD.replace(*change), "lab.yaml")
    text = str(e.value)
    assert text.startswith(f"lab.yaml: {field}") and "\n" not in text, text


def test_catalogue_show(tmp_path):
    r = runner.invoke(app, ["catalogue", "show", "--image", str(tmp_path / "c.png")])
    assert r.exit_code == 0 and "bolt_m20_100: 112.5×30×30 mm, bolt; carries when never" in r.stdout
    assert (tmp_path / "c.png").stat().st_size > 1000
    from seeplan.world.catalogue import packaged_catalogue
    from seeplan.world.shapes import Orientation
    from seeplan.world.stability import packaged_relation

    rel = packaged_relation(packaged_catalogue())
    for shape in ("bolt_m20_100", "nut_m20", "tube_r20"):  # what the shipped loads say of each on the table
        cap = rel.bears(shape, Orientation.VERT, None, None)
        said = "any load" if cap is None else "none" if cap == 0 else f"{cap} part" + "s" * (cap > 1)
        assert f"  {shape} vert: on the table, {said}" in r.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nshapes: {}\n")
    r = runner.invoke(app, ["catalogue", "show", str(bad)])
    assert r.exit_code == 2 and r.stderr.startswith("seeplan: ") and "shapes" in r.stderr
