"""Whole answers of the UQ commands, kept in the cache: the same question answered by a read.

``uqdrill propagate``, ``sensitivity``, ``calibrate``, ``map`` and ``advise`` are deterministic
functions of their command line, the content of the files it names, the package's code and the
versions of the libraries that compute with it (an integer ``--seed``, default 0). A command
that ends well (exit code 0) keeps what it printed and the output files it wrote in the cache
of fitted surrogates (`uqdrill._cache`, kind ``answer``); the same command again, from any
process, prints the same bytes and writes the same files without importing the numerical
stack or reading the database's samples.

The key of an answer holds:

- the command's words as given and the working folder (relative paths and the printed
  sentences depend on it);
- the sha256 of every input file a value of the command line names (the database with its
  journal and the files beside it that extend its name, such as its pre-fitted kernels; a
  record, a statistics file, a TOML file), and of the implicit ones (``advise``'s default
  database);
- `code_digest`: a sha256 of every ``.py`` file of the installed package and the versions of
  the libraries the answers are computed with;
- the ``UQDRILL_*`` settings of the environment (other than the cache's folder) and whether
  stdout and stderr are terminals (a progress bar is drawn only on a terminal).

An output the command line names (``--out``, ``--plot``, ``--raw-out``; a folder or a file) is
kept as the files the run created or changed there, up to `MAX_ANSWER_BYTES` in all (a larger
answer is not kept). A command that fails, or asks for ``--no-cache``, keeps nothing and reads
nothing; a damaged entry is recomputed (`uqdrill._cache.load`). ``uqdrill cache clear``
deletes the answers with the surrogates.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import os
import sys
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

#: The commands whose whole answer is kept.
ANSWERED = frozenset({"propagate", "sensitivity", "calibrate", "map", "advise"})
#: Options that name what a command writes (a folder or a file), by their ``dest``.
OUTPUT_DESTS = ("out", "plot", "raw_out")
#: Largest answer kept (printed text and files), bytes.
MAX_ANSWER_BYTES = 64 * 2**20
#: Layout of an answer entry; a change makes every kept answer a miss.
ANSWER_FORMAT = "answer-1"
#: Libraries whose version enters the key (what the answers are computed with).
LIBRARIES = (
    "numpy",
    "scipy",
    "scikit-learn",
    "chaospy",
    "numpoly",
    "SALib",
    "emcee",
    "h5py",
    "pint",
    "matplotlib",
    "xarray",
    "h5netcdf",
    "lasio",
    "pandas",
)
#: Environment settings that do not change an answer.
_ENV_IGNORED = frozenset({"UQDRILL_CACHE", "UQDRILL_CACHE_MAX"})

_PACKAGE = Path(__file__).resolve().parent.parent


def _normal(name: str) -> str:
    return name.lower().replace("-", "_").replace(".", "_")


def library_versions() -> dict[str, str]:
    """The installed version of each of `LIBRARIES` ("absent" if none), read from the names of
    the distributions' metadata folders on ``sys.path`` (``<name>-<version>.dist-info``): one
    listing per folder, instead of `importlib.metadata`'s search per name."""
    wanted = {_normal(n): n for n in LIBRARIES}
    found: dict[str, str] = {}
    for entry in sys.path:
        try:
            names = os.listdir(entry or ".")
        except OSError:
            continue
        for folder in names:
            stem, dot, kind = folder.rpartition(".")
            if not dot or kind not in ("dist-info", "egg-info"):
                continue
            name, _, version = stem.partition("-")
            lib = wanted.get(_normal(name))
            if lib is not None and lib not in found:  # the first on the path is imported
                found[lib] = version.partition("-")[0]
    return {n: found.get(n, "absent") for n in LIBRARIES}


def code_digest() -> str:
    """sha256 of the package's ``.py`` files (paths and bytes) and the libraries' versions."""
    h = hashlib.sha256(b"uqdrill-code 1\n")
    for path in sorted(_PACKAGE.rglob("*.py")):
        h.update(str(path.relative_to(_PACKAGE)).encode() + b"\n")
        h.update(path.read_bytes())
    for name, version in library_versions().items():
        h.update(f"{name}=={version}\n".encode())
    return h.hexdigest()


def input_hash(path: Path) -> str:
    """sha256 of an input file's bytes, of the files beside it that extend its name (a
    database's pre-fitted kernels ``<db>.map.json``, ``<db>.fit.json``, its checksum
    manifest), and of its journal folder's files if it has one."""
    import glob

    from uqdrill._cache import update_file_hash  # the cache's block-wise hash of a file

    h = hashlib.sha256()
    update_file_hash(h, path)
    for side in sorted(path.parent.glob(glob.escape(path.name) + ".*")):
        if side.is_file():
            h.update(b"beside " + side.name.encode() + b"\n")
            update_file_hash(h, side)
    journal = Path(str(path) + ".journal")
    if journal.is_dir():
        for entry in sorted(journal.iterdir()):
            if entry.is_file() and not entry.name.startswith("."):
                h.update(entry.name.encode() + b"\n")
                update_file_hash(h, entry)
    elif journal.is_file():
        update_file_hash(h, journal)
    return h.hexdigest()


def _values(args: argparse.Namespace) -> Iterator[tuple[str, str]]:
    for dest, value in sorted(vars(args).items()):
        if dest in OUTPUT_DESTS or callable(value):
            continue
        items = value if isinstance(value, list | tuple) else [value]
        for item in items:
            if isinstance(item, str | os.PathLike):
                yield dest, os.fspath(item)


def implicit_inputs(args: argparse.Namespace) -> list[Path]:
    """Input files a command reads that its command line does not name."""
    if args.command == "advise" and not getattr(args, "db", None):
        import uqdrill._data as _data

        return [_data.data_dir() / "envelope_sweep.h5"]
    return []


def answer_key(args: argparse.Namespace, words: list[str]) -> dict[str, Any] | None:
    """The key of the answer to ``uqdrill <words>``, or None when it cannot be kept (a value
    names a folder or the standard input, which has no content hash here)."""
    inputs: dict[str, str] = {}
    for dest, value in _values(args):
        if value == "-":
            return None
        path = Path(value)
        try:
            if path.is_dir():
                return None
            if path.is_file():
                inputs[f"{dest}={value}"] = input_hash(path)
        except (OSError, ValueError):  # unreadable, or not a path the system takes
            return None
    for path in implicit_inputs(args):
        try:
            inputs[f"implicit={path}"] = input_hash(path) if path.is_file() else "absent"
        except (OSError, ValueError):
            return None
    env = {k: v for k, v in sorted(os.environ.items()) if k.startswith("UQDRILL_")}
    for k in _ENV_IGNORED:
        env.pop(k, None)
    return {
        "command": args.command,
        "words": list(words),
        "cwd": os.getcwd(),
        "inputs": inputs,
        "code": code_digest(),
        "env": env,
        "tty": [_isatty(sys.stdout), _isatty(sys.stderr)],
    }


def _isatty(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def output_targets(args: argparse.Namespace) -> list[Path]:
    """What the command line names as outputs (folders or files)."""
    out = []
    for dest in OUTPUT_DESTS:
        value = getattr(args, dest, None)
        if isinstance(value, str | os.PathLike) and os.fspath(value) not in ("", "-"):
            out.append(Path(value))
    return out


def _snapshot(targets: list[Path]) -> dict[Path, tuple[int, int, int]]:
    seen: dict[Path, tuple[int, int, int]] = {}
    for target in targets:
        paths = (p for p in target.rglob("*")) if target.is_dir() else iter([target])
        for p in paths:
            try:
                st = p.stat()
            except OSError:
                continue
            if p.is_file():
                seen[p.resolve()] = (st.st_size, st.st_mtime_ns, st.st_ino)
    return seen


class _Tee(io.TextIOBase):
    """A text stream that writes through to ``stream`` and keeps a copy of what it wrote."""

    def __init__(self, stream: Any) -> None:
        self._stream = stream
        self.parts: list[str] = []

    def write(self, text: str) -> int:
        self.parts.append(text)
        return int(self._stream.write(text))

    def flush(self) -> None:
        self._stream.flush()

    def isatty(self) -> bool:
        return _isatty(self._stream)

    def fileno(self) -> int:
        return int(self._stream.fileno())

    @property
    def encoding(self) -> str:  # type: ignore[override]
        return str(getattr(self._stream, "encoding", "utf-8"))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


@contextmanager
def _recorded() -> Iterator[tuple[_Tee, _Tee]]:
    out, err = _Tee(sys.stdout), _Tee(sys.stderr)
    saved = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = out, err
    try:
        yield out, err
    finally:
        sys.stdout, sys.stderr = saved


def _write(path: Path, data: bytes) -> None:
    """Write ``path`` whole or not at all (a temporary file renamed over it); OSError if not."""
    import tempfile

    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # as the command's own open() makes it, not 0600
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _replay(answer: Mapping[str, Any]) -> None:
    for name, data in answer["files"].items():
        _write(Path(name), data)
    sys.stderr.write(answer["stderr"])
    sys.stdout.write(answer["stdout"])


def _valid(obj: Any) -> bool:
    return (
        isinstance(obj, dict)
        and isinstance(obj.get("stdout"), str)
        and isinstance(obj.get("stderr"), str)
        and isinstance(obj.get("files"), dict)
        and all(isinstance(k, str) and isinstance(v, bytes) for k, v in obj["files"].items())
    )


def answered(args: argparse.Namespace, words: list[str], run: Callable[[], int]) -> int:
    """Run ``run()`` (the command), or replay its kept answer; keep a good new answer."""
    import uqdrill._cache as _cache

    if args.command not in ANSWERED or not _cache.enabled() or getattr(args, "no_cache", False):
        return run()
    key = answer_key(args, words)
    if key is None:
        return run()
    targets = output_targets(args)
    try:
        if any(not t.resolve().parent.is_dir() for t in targets):
            return run()  # an output folder's parent is missing: the command says so
        before = _snapshot(targets)
    except (OSError, ValueError, RuntimeError):  # not paths the system takes: the command says
        return run()
    kept = _cache.load("answer", key, ANSWER_FORMAT, check=_valid)
    if kept is not None:
        try:
            _replay(kept)
            return 0
        except OSError:
            pass  # an output that cannot be written: the command itself says why
    with _recorded() as (out, err):
        code = run()
    if code != 0 or not _cache.enabled():  # failed, or switched off on the way
        return code
    files: dict[str, bytes] = {}
    size = sum(len(s) for s in out.parts) + sum(len(s) for s in err.parts)
    try:
        after = _snapshot(targets)
    except (OSError, ValueError, RuntimeError):
        return code
    for path, stat in after.items():
        if before.get(path) == stat:
            continue  # there before, untouched: not part of this answer
        size += stat[0]
        if size > MAX_ANSWER_BYTES:
            return code
        try:
            files[str(path)] = path.read_bytes()
        except OSError:
            return code
    answer = {"stdout": "".join(out.parts), "stderr": "".join(err.parts), "files": files}
    _cache.store("answer", key, ANSWER_FORMAT, answer)
    return code


__all__ = ["ANSWERED", "answer_key", "answered", "code_digest"]
