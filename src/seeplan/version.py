"""The package's version, from its installed metadata (pyproject.toml's)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("seeplan")
except PackageNotFoundError:  # pragma: no cover  (run from a source tree that is not installed)
    __version__ = "0+unknown"
