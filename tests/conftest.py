import os
from pathlib import Path

import pytest

from seeplan.world.loader import load_instance


def shared_pcl_dir() -> Path:
    """The real Kinect clouds: $SEEPLAN_PCL_DIR, or ../shared/data/pcl beside the
    checkout, or /work/shared/data/pcl (they are never copied into the repo)."""
    candidates = [os.environ.get("SEEPLAN_PCL_DIR"),
                  Path(__file__).resolve().parents[2] / "shared" / "data" / "pcl",
                  Path("/work/shared/data/pcl")]
    for c in candidates:
        if c and (Path(c) / "milk_cartoon_all_small_clorox.pcd").is_file():
            return Path(c)
    return Path(candidates[1])

INSTANCES = ("instance1", "instance2", "instance3")


@pytest.fixture(autouse=True)
def _packaged_catalogue_after_each_test():
    """``--catalogue`` activates a catalogue for the rest of the process; in
    tests that process is pytest's, so every test starts from the packaged one."""
    from seeplan.world.catalogue import active_catalogue, packaged_catalogue, use_catalogue

    yield
    if active_catalogue().path is not None:
        use_catalogue(packaged_catalogue())


@pytest.fixture(params=INSTANCES)
def instance(request):
    return load_instance(request.param)
