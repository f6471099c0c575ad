"""The priors of a perceived scene: ``extents`` (for every perceived object,
the catalogue shapes whose dimensions fit its bottom-up height and footprint,
:func:`seeplan.perception.extents.blob_candidates`), or one of the core's
priors by name."""

from __future__ import annotations

from seeplan.feasibility.priors import CandidatePrior, Prior, simple_prior
from seeplan.perception.extents import blob_candidates
from seeplan.perception.perceive import Perception
from seeplan.world.catalogue import Catalogue


def extents_prior(p: Perception, catalogue: Catalogue) -> CandidatePrior:
    """Candidate shapes of every perceived object (an object nothing fits
    may be any catalogue shape)."""
    camera = p.support.frame_from_camera[:3, 3]
    fx = p.cloud.camera.intrinsics.fx if p.cloud.camera is not None else 525.0
    return CandidatePrior({b.name: blob_candidates(b, camera, fx, catalogue) for b in p.objects})


def scene_prior(name: str, p: Perception, catalogue: Catalogue) -> Prior:
    """The prior of this name for a perceived scene (``extents`` reads the
    bottom-up measures of its objects)."""
    if name == "extents":
        return extents_prior(p, catalogue)
    return simple_prior(name)
