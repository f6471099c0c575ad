import pytest

from seeplan.world import Cell, Grid, Orientation, blocks, stable
from seeplan.world.catalogue import packaged_catalogue
from seeplan.world.checks import ReachCheck, StackCheck, move_checks
from seeplan.world.geometry import CheckModel
from seeplan.world.loader import load_instance, load_problem
from seeplan.world.task import Move

CATALOGUE = packaged_catalogue().shapes  # the packaged shapes, by name

V, X, Y = Orientation.VERT, Orientation.HORIZ_X, Orientation.HORIZ_Y
BOLT = CATALOGUE["bolt_m20_100"]
F20 = CATALOGUE["aluprofil_f20_100_gray"]
NUT20 = CATALOGUE["nut_m20"]
NUT30 = CATALOGUE["nut_m30"]


@pytest.mark.parametrize(
    "front, behind",
    [("loc_0x0", "loc_1x0"), ("loc_0x0", "loc_0x1"), ("loc_1x0", "loc_2x1")],
)
def test_in_front_examples(front, behind):
    g = Grid()
    assert g.in_front(g.cell(front), g.cell(behind))
    assert not g.in_front(g.cell(behind), g.cell(front))


def test_nothing_in_front_of_the_front_right_corner():
    assert Grid().front_of(Cell(0, 0)) is None


def test_every_other_cell_has_a_neighbouring_front_cell():
    g = Grid()
    for c in g.cells:
        f = g.front_of(c)
        if c == Cell(0, 0):
            continue
        assert f is not None and f != c
        assert abs(f.x - c.x) <= 1 and abs(f.y - c.y) <= 1
        assert f.x <= c.x and f.y <= c.y


def test_in_front_follows_a_moved_shoulder():
    g = Grid(shoulder=(-1.0, 1.0))  # shoulder beside column 1
    assert g.front_of(Cell(1, 1)) == Cell(0, 1)


@pytest.mark.parametrize(
    "upper, r_u, lower, r_l, expected",
    [
        (BOLT, X, F20, X, False),  # a bolt lying on a profile rolls off
        (BOLT, Y, F20, X, False),
        (BOLT, V, F20, X, True),  # a standing bolt on a lying profile
        (F20, X, F20, X, True),  # two lying profiles aligned
        (F20, Y, F20, Y, True),
        (F20, X, F20, Y, False),  # crossed
        (NUT20, V, BOLT, V, False),  # nothing on a bolt
        (F20, V, BOLT, X, False),
        (F20, X, NUT20, V, False),  # overlap too small
        (BOLT, V, NUT30, V, True),
        (NUT20, V, NUT30, X, False),  # a lying nut offers no top
        (F20, V, F20, V, True),  # tipping angle atan(10/50) = 11.3°
        (BOLT, V, F20, V, False),  # overlap 400/900 < 0.5
    ],
)
def test_stability_table(upper, r_u, lower, r_l, expected):
    assert stable(upper, r_u, lower, r_l) is expected


@pytest.mark.parametrize(
    "shape, r, expected",
    [(BOLT, V, True), (F20, V, True), (BOLT, X, False), (NUT30, V, False), (F20, Y, False)],
)
def test_blocks(shape, r, expected):
    assert blocks(shape, r) is expected


def test_footprints_follow_the_orientation():
    assert F20.footprint(X) == (100, 20)
    assert F20.footprint(Y) == (20, 100)
    assert F20.footprint(V) == (20, 20)
    assert F20.height(V) == 100 and F20.height(X) == 20


def test_instance1_checks_of_the_blind_move():
    inst = load_instance("instance1")
    p = inst.problem
    checks = move_checks(p.grid, p.init, Move("obj1", "loc_2x1", Y), model=CheckModel())
    assert checks == [ReachCheck("sco1", "loc_0x0", V, "obj1", "loc_0x1")]
    assert checks[0].fails(inst.shapes.__getitem__, p.thresholds)


def test_stack_check_generated_for_object_destination():
    p = load_problem("instance3")
    checks = move_checks(p.grid, p.init, Move("obj1", "sco1", X), model=CheckModel())
    assert StackCheck("obj1", X, "sco1", V) in checks


def test_state_queries():
    p = load_problem("instance3")
    s = p.init.moved("obj1", "sco1", V).moved("obj2", "obj1", V)
    assert s.is_below("loc_0x0", "obj2") and s.is_below("sco1", "obj2")
    assert s.table_cell("obj2") == "loc_0x0"
    assert not s.is_below("obj2", "obj1")
    for cell in {*s.is_at.values(), *(c.name for c in p.grid.cells)}:  # the index the reach checks read
        assert s.in_cell(cell) == tuple(o for o in s.objects if s.table_cell(o) == cell), cell


def test_one_point_to_cell_rule_its_centre_and_its_clamp():
    from seeplan.world.grid import Cell, Grid

    g = Grid(4, 3, 0.1)
    for c in g.cells:
        x, y = g.centre(c)
        assert g.cell_at(x, y) == c == g.cell_at(x + 0.049, y - 0.049) == g.nearest(x, y)
        assert g.cell_at(x + 0.051, y) == Cell(c.x + 1, c.y)
    assert g.cell_at(-0.2, 0.55) == Cell(-2, 6) and not g.contains(g.cell_at(-0.2, 0.55))
    assert g.nearest(-0.2, 0.55) == Cell(0, 2)  # off the grid: the nearest edge cell
