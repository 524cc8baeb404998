"""The layering contract of ``[tool.importlinter]`` in pyproject.toml, checked two ways.

1. import-linter itself, on the source tree. It runs in a fresh interpreter without ``site``
   (``-S``): the editable install's import redirect puts the checkout on ``uqdrill.__path__``,
   and import-linter would then read the scripts in ``studies/`` in place of
   ``uqdrill.studies.*`` and take ``bench/`` and ``tests/`` for subpackages.
2. The same rules read from the same table by ``ast`` over ``uqdrill/`` (every import, in
   function bodies and ``TYPE_CHECKING`` blocks too), so that the contract holds even where
   import-linter is not installed, and a broken rule names the file and line.

The rules: a stage imports only the stages below it (``maps`` and ``calibrate`` not each
other); nothing outside ``uqdrill.X`` imports a private module ``uqdrill.X._y`` or a private
name of ``uqdrill.X``; no stage imports the top-level package ``uqdrill`` (it re-exports every
stage). The top-level private modules (``uqdrill._data``, ``uqdrill._io``, ...) sit below all.
"""

from __future__ import annotations

import ast
import subprocess
import sys
import sysconfig
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "uqdrill"
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]


def _contract(kind: str) -> dict:
    return next(c for c in CONFIG["contracts"] if c["type"] == kind)


def _layers() -> tuple[dict[str, int], set[int]]:
    """Rank of each top-level module (higher imports lower), and the ranks whose members are
    independent of each other."""
    rank: dict[str, int] = {}
    independent: set[int] = set()
    layers = _contract("layers")["layers"]
    for i, layer in enumerate(layers):
        r = len(layers) - i
        sep = "|" if "|" in layer else ":"
        if sep == "|":
            independent.add(r)
        for name in layer.split(sep):
            rank[name.strip()] = r
    return rank, independent


def _ignored() -> set[tuple[str, str]]:
    pairs = _contract("private_modules").get("ignored_imports", [])
    return {tuple(part.strip() for part in p.split("->")) for p in pairs}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(name: str, is_package: bool, text: str) -> list[tuple[int, str, list[str]]]:
    """``(line, module, names)`` of every ``uqdrill`` import of module ``name`` (its source
    ``text``), relative ones resolved."""
    package = name if is_package else name.rpartition(".")[0]
    out: list[tuple[int, str, list[str]]] = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name, []) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join([*base, module] if module else base)
            out.append((node.lineno, module, [a.name for a in node.names]))
    return [entry for entry in out if entry[1].split(".")[0] == "uqdrill"]


def _is_private(part: str) -> bool:
    return part.startswith("_") and not part.startswith("__")


def _violations(modules: list[tuple[str, bool, str]]) -> list[str]:
    """The broken rules in ``modules`` (``(name, is_package, source)`` each)."""
    rank, independent = _layers()
    ignored = _ignored()
    found: list[str] = []
    for importer, is_package, text in modules:
        parts = importer.split(".")
        if len(parts) < 2:
            continue  # the top-level package re-exports every stage
        stage = parts[1]
        for line, module, names in _imports(importer, is_package, text):
            where = f"{importer}:{line}"
            target = module.split(".")
            if len(target) == 1:
                found.append(f"{where}: imports the top-level package `uqdrill`")
                continue
            other = target[1]
            if other == stage:
                continue
            if rank[other] > rank[stage] or (
                rank[other] == rank[stage] and rank[stage] in independent
            ):
                found.append(f"{where}: {stage} imports {module} (not below it)")
            # a top-level private module (uqdrill._data, ...) is shared by every stage
            private = [p for p in target[2:] if _is_private(p)]
            private += [n for n in names if _is_private(n)]
            if private and (importer, module) not in ignored:
                found.append(
                    f"{where}: imports {', '.join(private)} of {module}, private to uqdrill.{other}"
                )
    return found


def _package_modules() -> list[tuple[str, bool, str]]:
    return [
        (_module_name(p), p.name == "__init__.py", p.read_text())
        for p in sorted(PACKAGE.rglob("*.py"))
    ]


def test_every_top_level_module_has_a_layer():
    rank, _ = _layers()
    tops = {p.stem for p in PACKAGE.glob("*.py") if p.name != "__init__.py"}
    tops |= {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert tops <= set(rank), f"not in a layer: {sorted(tops - set(rank))}"


def test_imports_follow_the_layers_and_keep_private_modules_private():
    found = _violations(_package_modules())
    assert not found, "\n".join(found)


def test_the_checker_finds_each_kind_of_broken_rule():
    """An upward import in a function body, a reach into another stage's private module, a
    private name, a sibling import and the top-level package are found; the allowed kinds
    (below, same stage, shared plumbing, relative) are not."""
    bad = (
        "import uqdrill\n"
        "def f():\n"
        "    from uqdrill.uq import propagate\n"
        "    from uqdrill.params._toml import text_hash\n"
        "    from uqdrill.params import _units\n"
    )
    found = _violations([("uqdrill.space._probe", False, bad)])
    assert len(found) == 4, found
    assert "uqdrill.space._probe:3: space imports uqdrill.uq (not below it)" in found
    sibling = _violations([("uqdrill.maps._probe", False, "from uqdrill.calibrate import x\n")])
    assert sibling == ["uqdrill.maps._probe:1: maps imports uqdrill.calibrate (not below it)"]
    good = (
        "from uqdrill.params import paper_parameters\n"
        "from uqdrill.space._designs import qmc\n"
        "from uqdrill._io import write_json\n"
        "from . import _designs\n"
    )
    assert _violations([("uqdrill.space._probe", False, good)]) == []


def _run_import_linter() -> subprocess.CompletedProcess[str]:
    """import-linter on the source tree, in an interpreter without ``site`` (see above)."""
    paths = sysconfig.get_paths()
    script = (
        "import sys\n"
        f"sys.path[:0] = [{str(ROOT)!r}, {paths['purelib']!r}, {paths['platlib']!r}]\n"
        "from importlinter.cli import lint_imports\n"
        "sys.exit(lint_imports(no_cache=True, no_logo=True))\n"
    )
    return subprocess.run(
        [sys.executable, "-S", "-c", script], cwd=ROOT, capture_output=True, text=True
    )


def test_import_linter_contracts_hold():
    pytest.importorskip("importlinter")
    run = _run_import_linter()
    assert "Analyzed" in run.stdout, run.stdout + run.stderr
    assert run.returncode == 0, run.stdout + run.stderr


if __name__ == "__main__":  # `python tests/test_layers.py`: the import-linter report, for CI
    result = _run_import_linter()
    print(result.stdout + result.stderr, end="")
    sys.exit(result.returncode)
