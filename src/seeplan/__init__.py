"""seeplan: look only where the plan needs it.

Integration of 3D object recognition and task planning for tabletop
manipulation (after Duff, Erdem & Patoglu 2013).  The Python API
(:mod:`seeplan.api`) is importable from here::

    import seeplan
    res = seeplan.plan("instance1", strategy="int")
    print(res.status, res.plans[0], res.stats.perception_queries)
"""

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (the `seeplan` script starts faster)

_API = ("load_instance", "plan", "read_frame", "perceive", "bottom_up", "solve", "solve_scene", "PlanResult",
        "explain_result", "load_catalogue", "ROBOCUP", "Catalogue", "CatalogueError", "InstanceError",
        "PerceptionError", "StageError", "Options", "Status", "Solved", "UnknownShapes", "run", "Episode", "Faults",
        "FaultError")

if TYPE_CHECKING:  # pragma: no cover
    from seeplan.api import (  # noqa: F401
        ROBOCUP,
        Catalogue,
        CatalogueError,
        Episode,
        FaultError,
        Faults,
        InstanceError,
        Options,
        PerceptionError,
        PlanResult,
        Solved,
        StageError,
        Status,
        UnknownShapes,
        bottom_up,
        explain_result,
        load_catalogue,
        load_instance,
        perceive,
        plan,
        read_frame,
        run,
        solve,
        solve_scene,
    )


def __getattr__(name: str):
    """The API loads on first use, so ``import seeplan`` stays light (no clingo, no Open3D)."""
    if name == "__version__":  # read from the installed metadata on first use (60 ms at import)
        from seeplan.version import __version__

        return __version__
    if name in _API:
        from seeplan import api  # lazy: clingo and Open3D load on first use, not at import

        return getattr(api, name)
    raise AttributeError(f"module 'seeplan' has no attribute {name!r}")


__all__ = ["__version__", *_API]
