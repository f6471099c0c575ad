"""The recognition oracle's source: top-down recognition of a perceived
object's cluster, on demand.  Wrap it in :class:`~seeplan.feasibility.oracle.Oracle`
to count, cache and time the queries like any other source."""

from __future__ import annotations

from collections.abc import Callable

from seeplan.perception import models
from seeplan.perception.perceive import Perception
from seeplan.perception.recognize import Recognition, recognise
from seeplan.world.shapes import Shape


class RecognitionSource:
    """Recognises objects of one perceived scene by name."""

    def __init__(
        self,
        perception: Perception,
        db: models.ModelDatabase,
        on_result: Callable[[str, Recognition], None] | None = None,
    ) -> None:
        self.perception = perception
        self.db = db  # recognition answers with the shapes of its catalogue
        self.on_result = on_result
        self.results: dict[str, Recognition] = {}

    def recognise(self, obj: str) -> Shape:
        blob = self.perception.object(obj)
        support = self.perception.support
        rec = recognise(
            self.db,
            support.points[blob.indices],
            self.perception.cloud.rgb[blob.indices],
            support.frame_from_camera[:3, 3],
            obj,
        )
        self.results[obj] = rec
        if self.on_result is not None:
            self.on_result(obj, rec)
        return self.db.catalogue.shape(rec.shape)
