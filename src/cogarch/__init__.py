"""cogarch: integrated cognitive architecture for robot learning of action and language."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("cogarch")  # the one version number is in pyproject.toml
except PackageNotFoundError:  # a source tree that was never installed
    __version__ = "unknown"
