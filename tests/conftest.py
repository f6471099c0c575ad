import pytest

from seeplan.world.loader import load_problem

INSTANCES = ("instance1", "instance2", "instance3")


@pytest.fixture(params=INSTANCES)
def instance(request):
    return load_problem(request.param)
