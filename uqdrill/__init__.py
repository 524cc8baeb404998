"""uqdrill: surrogate-based uncertainty quantification for drill-string dynamics.

The data flows ``parameters -> solver -> sweep database -> surrogate -> propagated
distributions -> figures/reports``; each stage is a subpackage and its public API is
re-exported here.
"""

from uqdrill._version import __version__

# --- parameters ---
# --- simulation ---
# --- sweep ---
# --- uq ---

__all__ = [
    "__version__",
]
