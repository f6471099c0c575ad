import os
from pathlib import Path

import pytest
from hypothesis import settings

# The same examples on every run: a property test whose random draw hits a costly case once in a
# while made the suite's time swing by a minute; a failing example is still found and shown.
settings.register_profile("seeplan", derandomize=True)
settings.load_profile("seeplan")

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


@pytest.fixture(params=INSTANCES)
def instance(request):
    return load_instance(request.param)
