"""cogarch's own exceptions and warnings.

Every error that a user's input can cause (a bad configuration, a malformed data file, a corrupt
or foreign model directory, a wrong call of the library) is a :class:`CogarchError`. The command
line turns exactly these into one line on stderr and exit status 2; any other exception is a bug
and keeps its traceback. Each class also derives from :class:`ValueError`, the exception Python
code expects for bad values, so ``except ValueError`` keeps working.

A broken invariant (a NaN inside the message-passing graph, a message of the wrong shape that
a module of the package produced, counts that disagree with the steps learnt) is not the
user's to fix: it is an :class:`InternalError`, a :class:`RuntimeError` and not a
:class:`CogarchError`, so the command line shows its traceback and exits with status 1.
"""

from __future__ import annotations

__all__ = [
    "CogarchError",
    "CogarchWarning",
    "ConfigError",
    "DataError",
    "InputError",
    "InternalError",
    "ModelFileError",
    "NotFittedError",
]


class CogarchError(ValueError):
    """Base of every error a user's input can cause."""


class InputError(CogarchError):
    """Bad arguments to a function or a command (shapes, ranges, unknown names)."""


class ConfigError(CogarchError):
    """A configuration key that is unknown, of the wrong type or out of range (named in it)."""


class DataError(CogarchError):
    """A malformed dataset or observation (the message names the file, row and column)."""


class ModelFileError(CogarchError):
    """A model, checkpoint or run directory that is missing, corrupt or of another version."""


class NotFittedError(CogarchError):
    """A model used before it has learnt anything."""


class InternalError(RuntimeError):
    """A broken invariant of the package's own code: a bug, reported with its traceback."""


class CogarchWarning(UserWarning):
    """Base of cogarch's warnings (the CLI prints them as one plain line on stderr)."""
