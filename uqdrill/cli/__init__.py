"""The ``uqdrill`` command line: thin subcommands over the library API."""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Sequence

from uqdrill._version import __version__

# Each module defines ``add_parser(subparsers)`` which registers one subcommand and sets
# ``func`` (a callable taking the parsed namespace and returning an exit code).
_SUBCOMMANDS = ("simulate", "sweep", "propagate", "reproduce")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="uqdrill",
        description="Surrogate-based uncertainty quantification for drill-string dynamics.",
    )
    parser.add_argument("--version", action="version", version=f"uqdrill {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _SUBCOMMANDS:
        importlib.import_module(f"uqdrill.cli._{name}").add_parser(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    return int(args.func(args) or 0)


__all__ = ["build_parser", "main"]
