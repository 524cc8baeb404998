"""The ``uqdrill`` command line: thin subcommands over the library API.

Every command ends in a sentence: on success its output, on a problem one line
``uqdrill <command>: error: <what>`` and one ``  hint: <what to change>``, with exit code 2
when the command line asks for something impossible (argparse's own code) and 1 when the work
failed. ``--traceback`` shows the Python traceback of an unexpected error instead. A closed
pipe (``uqdrill propagate ... | head -1``) ends quietly. The rules every command follows are
in ``docs/cli-rules.md`` and `uqdrill.cli._rules`.
"""

from __future__ import annotations

import argparse
import importlib
import io
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

from uqdrill._errors import UqdrillError
from uqdrill._limits import MemoryBudgetError
from uqdrill._version import __version__
from uqdrill.cli._answers import answered
from uqdrill.cli._common import (
    EXIT_FAILURE,
    EXIT_USAGE,
    CommandError,
    describe,
    join_negative_values,
)
from uqdrill.cli._rules import cli_words

# Each module defines ``add_parser(subparsers)`` which registers one subcommand and sets
# ``func`` (a callable taking the parsed namespace and returning an exit code).
_SUBCOMMANDS = (
    "simulate",
    "sweep",
    "propagate",
    "sensitivity",
    "reproduce",
    "calibrate",
    "map",
    "advise",
    "params",
    "cache",
)
#: Exit code after Ctrl-C (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130
#: Exit code after the reader of the output went away (128 + SIGPIPE, as shells report it).
EXIT_CLOSED_PIPE = 141


class _Parser(argparse.ArgumentParser):
    """argparse's parser whose errors end with a hint, like every other error of the CLI."""

    def error(self, message: str) -> NoReturn:
        if message.startswith("argument -"):  # "argument --wob: ..." -> "--wob: ..."
            message = message[len("argument ") :]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n  hint: see `{self.prog} --help`\n")


def build_parser() -> argparse.ArgumentParser:
    """The ``uqdrill`` parser with every subcommand registered."""
    parser = _Parser(
        prog="uqdrill",
        description="Surrogate-based uncertainty quantification for drill-string dynamics.",
    )
    parser.add_argument("--version", action="version", version=f"uqdrill {__version__}")
    parser.add_argument(
        "--traceback",
        action="store_true",
        help="show the Python traceback of an unexpected error (for bug reports)",
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _SUBCOMMANDS:
        importlib.import_module(f"uqdrill.cli._{name}").add_parser(subparsers)
    return parser


def _error(command: str, message: str, hint: str) -> None:
    print(f"uqdrill {command}: error: {message}", file=sys.stderr)
    if hint:
        print(f"  hint: {hint}", file=sys.stderr)


def _budget_error(exc: BaseException) -> MemoryBudgetError | None:
    """The `MemoryBudgetError` that ``exc`` is or was raised from, if any."""
    seen: BaseException | None = exc
    while seen is not None:
        if isinstance(seen, MemoryBudgetError):
            return seen
        seen = seen.__cause__ or seen.__context__
    return None


def _silence_stdout() -> None:
    """Point stdout at the null device: the reader is gone, and Python's own flush at exit
    would otherwise fail again on the closed pipe."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError, io.UnsupportedOperation):
        pass  # stdout is not a file (captured in tests): nothing to flush at exit


def _run(args: argparse.Namespace, words: list[str], *, keep: bool) -> int:
    """The command's exit code; with ``keep``, its answer kept or replayed (`answered`)."""
    if keep:
        return answered(args, words, lambda: int(args.func(args) or 0))
    return int(args.func(args) or 0)


def main(argv: Sequence[str] | None = None, *, answers: bool | None = None) -> int:
    """Run ``uqdrill`` with ``argv`` (default ``sys.argv[1:]``); return the exit code.

    ``answers``: keep and replay the whole answers of the UQ commands (`uqdrill.cli._answers`);
    default True for the command line itself (``argv`` None: the ``uqdrill`` script and
    ``python -m uqdrill.cli``), False for a call from Python with its own ``argv`` (a test
    that patches the library must run it, not read an answer).
    """
    parser = build_parser()
    words = list(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(join_negative_values(words))
    except SystemExit as exc:  # --help and --version end here; a refused option returns 2
        if exc.code in (0, None):
            raise
        return int(exc.code) if isinstance(exc.code, int) else EXIT_USAGE
    if args.command is None:
        parser.print_help()
        return EXIT_USAGE
    try:
        code = _run(args, words, keep=argv is None if answers is None else answers)
        sys.stdout.flush()  # a closed pipe is found here, not in Python's flush at exit
        return code
    except (CommandError, MemoryBudgetError) as exc:
        budget = _budget_error(exc)
        if budget is not None:  # a size set too large, wherever it was refused: exit 2
            _error(args.command, describe(budget), budget.hint)
            return EXIT_USAGE
        assert isinstance(exc, CommandError)
        _error(args.command, cli_words(exc.message), cli_words(exc.hint))
        return exc.exit_code
    except UqdrillError as exc:  # a library error that a command did not turn into a sentence
        _error(args.command, cli_words(describe(exc)), "the message says what to change")
        return EXIT_FAILURE
    except BrokenPipeError:  # the reader closed the pipe (`| head -1`): nothing more to say
        _silence_stdout()
        return EXIT_CLOSED_PIPE
    except KeyboardInterrupt:
        _error(args.command, "interrupted", "rerun the same command to continue where possible")
        return EXIT_INTERRUPTED
    except Exception as exc:
        if args.traceback:
            raise
        _error(
            args.command,
            f"unexpected {type(exc).__name__}: {describe(exc)}",
            "this is a bug in uqdrill; rerun with `uqdrill --traceback ...` and report the output",
        )
        return EXIT_FAILURE


__all__ = ["main"]
