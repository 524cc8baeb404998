"""The top-level command: registration of every subcommand, --version, light imports."""

from __future__ import annotations

import subprocess
import sys

import pytest

from uqdrill import __version__
from uqdrill.cli import build_parser, main


def test_every_subcommand_is_registered_with_help(capsys):
    parser = build_parser()
    for name in ("simulate", "sweep", "propagate", "reproduce"):
        with pytest.raises(SystemExit) as info:
            parser.parse_args([name, "--help"])
        assert info.value.code == 0
        assert name in capsys.readouterr().out


def test_version_and_no_command(capsys):
    with pytest.raises(SystemExit):
        main(["--version"])
    assert __version__ in capsys.readouterr().out
    assert main([]) == 2


def test_cli_method_names_match_the_library():
    from uqdrill.cli._propagate import METHODS as CLI_METHODS
    from uqdrill.cli._propagate import PAPER_MOMENTS
    from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE
    from uqdrill.uq._propagate import METHODS

    assert tuple(CLI_METHODS) == tuple(METHODS)
    assert PAPER_MOMENTS == (PAPER_MEAN, PAPER_VARIANCE)


def test_building_the_parser_does_not_import_the_uq_stack():
    code = (
        "import sys, uqdrill.cli; uqdrill.cli.build_parser(); "
        "print('chaospy' in sys.modules, 'sklearn' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
