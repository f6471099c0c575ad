"""INT does not depend on the objects' names: renamed, an instance gives the same queries and the
same plans, renamed."""

from dataclasses import replace

import pytest

from seeplan.endtoend.instance import plan_instance
from seeplan.feasibility.priors import CandidatePrior, simple_prior
from seeplan.strategies import Options
from seeplan.world.random_instances import random_task_instance
from seeplan.world.state import State
from seeplan.world.task import Goal, Instance


def _renamed(inst: Instance) -> tuple[Instance, dict[str, str]]:
    """The instance with its objects renamed so that their order by name is reversed."""
    objs = sorted(inst.problem.objects)
    m = {o: f"r{len(objs) - k:02d}{o}" for k, o in enumerate(objs)}
    f = lambda x: m.get(x, x)  # noqa: E731
    p = inst.problem
    init = State.of({f(o): f(loc) for o, loc in p.init.at}, {f(o): r for o, r in p.init.ori})
    goal = Goal(below=tuple((f(a), f(b)) for a, b in p.goal.below), at=tuple((f(a), f(b)) for a, b in p.goal.at),
                orientation=tuple((f(a), r) for a, r in p.goal.orientation))
    return Instance(replace(p, init=init, goal=goal), {f(o): s for o, s in inst.shapes.items()}), m


def _prior(name: str, inst: Instance, m: dict[str, str] | None = None):
    """A simple prior, or per-object candidates (as the extents prior gives): the true shape and
    the catalogue's next two, in the instance's names (renamed by ``m``)."""
    if name != "objects":
        return simple_prior(name)
    cat = inst.catalogue
    names = cat.names
    by = {o: tuple(cat.shape(names[(names.index(s.name) + k) % len(names)]) for k in range(3))
          for o, s in inst.shapes.items()}
    return CandidatePrior({(m or {}).get(o, o): c for o, c in by.items()})


@pytest.mark.parametrize("prior", ["catalogue", "none", "objects"])
def test_int_is_the_same_under_renaming(prior):
    for seed in range(40):
        inst = random_task_instance(seed)
        ren, m = _renamed(inst)
        a = plan_instance(inst, "int", Options(prior=_prior(prior, inst)))
        b = plan_instance(ren, "int", Options(prior=_prior(prior, inst, m)))
        assert a.perception_queries == b.perception_queries, (prior, seed)
        assert [[(m[x.obj], m.get(x.to, x.to), x.orientation) for x in jp.plan.moves] for jp in a.plans] == \
            [[(x.obj, x.to, x.orientation) for x in jp.plan.moves] for jp in b.plans], (prior, seed)


def test_task_objects_are_declared_by_the_instance_not_by_a_name_prefix():
    from seeplan.world.loader import instance_to_dict, parse_instance
    from seeplan.world.tasks import task_dict

    inst = parse_instance("name: t\nobjects:\n  obj9: {shape: nut_m20, at: loc_0x0, orientation: vert}\n"
                          "  mark: {shape: nut_m30, at: loc_1x1, orientation: vert, task: true}\n"
                          "  piece: {shape: bolt_m20_100, at: loc_2x2, orientation: vert}\n"
                          "goal: [{below: [loc_4x2, piece]}]\nmax_steps: 2\n")
    assert set(task_dict(inst.problem, inst.task)["objects"]) == {"mark", "piece"}  # obj9: neither declared nor in the goal
    assert instance_to_dict(inst)["objects"]["mark"]["task"] is True
    assert "task" not in instance_to_dict(inst)["objects"]["obj9"]
