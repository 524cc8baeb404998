"""The base class of every error (and warning) that uqdrill raises on purpose.

Each specific class keeps its standard base too (``class SpaceError(UqdrillError, ValueError)``),
so code catching ``ValueError`` still catches it; ``except UqdrillError`` catches them all.
"""

from __future__ import annotations

__all__ = ["UqdrillError"]


class UqdrillError(Exception):
    """A problem uqdrill reports on purpose (bad input, a failed run, a damaged file, ...)."""
