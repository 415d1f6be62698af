"""Exception hierarchy shared by every mosaicist package.

The CLI maps :class:`InputError` (and its subclasses) to a one-line message
and exit code 2; :class:`InvariantError` signals a bug in an algorithm (an
output that would overlap or leave its domain) and maps to exit code 1.
"""

from __future__ import annotations


class MosaicistError(Exception):
    """Base class of all errors raised on purpose by mosaicist."""


class InputError(MosaicistError, ValueError):
    """Bad user input: an unreadable file, an unknown name, a bad parameter.

    Parameters
    ----------
    message : str
        What is wrong, in one line.
    source : str, optional
        The file or argument the problem is in; prefixed to the message.
    """

    def __init__(self, message: str, source: str | None = None):
        self.message = message
        self.source = source
        super().__init__(f"{source}: {message}" if source else message)

    def with_source(self, source: str) -> "InputError":
        """The same error (same class) naming ``source`` instead."""
        return type(self)(self.message, source)


class GeometryError(InputError):
    """A polygon that is empty, degenerate or self-intersecting."""


def describe(exc: BaseException) -> str:
    """A parsing exception in words, without Python's exception names.

    ``KeyError('exterior')`` becomes ``missing field 'exterior'``; ``TypeError``
    and ``ValueError`` keep their message; anything else its message or class.
    """
    if isinstance(exc, KeyError):
        return f"missing field {exc.args[0]!r}" if exc.args else "missing field"
    if isinstance(exc, IndexError):
        return "too few values"
    text = str(exc).strip().splitlines()
    return text[0] if text else exc.__class__.__name__


class InvariantError(MosaicistError, RuntimeError):
    """An output violates a guaranteed invariant (overlap, outside the domain)."""
