"""cogarch: integrated cognitive architecture for robot learning of action and language."""


def __getattr__(name: str) -> str:
    """``cogarch.__version__``, read from the installed package's metadata when first asked for
    (``importlib.metadata`` is a noticeable share of a command's start-up)."""
    if name != "__version__":
        raise AttributeError(f"module 'cogarch' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("cogarch")  # the one version number is in pyproject.toml
    except PackageNotFoundError:  # a source tree that was never installed
        return "unknown"
