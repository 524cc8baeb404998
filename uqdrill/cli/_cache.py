"""``uqdrill cache``: what the cache of fitted surrogates holds, clear it, fill it for a database.

Fitted surrogates are kept in the user's cache folder (``$UQDRILL_CACHE`` overrides it, ``off``
switches it off), one entry per database content, QoI, method, settings and code version
(`uqdrill._cache`). ``--no-cache`` on the UQ commands (`add_no_cache_option`) fits afresh and
keeps nothing.

Beside the surrogates the same folder keeps *answers* that are deterministic functions of
their inputs, so that asking the same question again costs a read (`CACHED_ANSWERS`): each is
keyed by a content hash of every input — the database's content, the law as it enters the
computation, the grid, the record, every setting, the seed (an integer; a random generator
is never cached) and the source of the code that computes it — and is exactly what the
computation gives (the same numbers, the output files the same bytes).
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from uqdrill.cli._common import CommandFailure, UsageError, add_command, check_input_file, describe

#: What the cache keeps besides the fitted surrogates (kind -> what), for ``--help``.
CACHED_ANSWERS = {
    "map-result": "a stability map's fields for the same database, law, grid and settings",
    "map-figure, map-netcdf": "its figures and netCDF (PNG and file bytes)",
    "calibrate-posterior": "a calibration's MCMC chain for the same likelihood (surrogate, "
    "record statistics, noise), prior, sampler settings and seed",
    "calibrate-output, calibrate-predictive": "its figures, netCDF and posterior predictive",
    "advice, advice-output": "an advice for the same record content, database and settings, "
    "its page and netCDF",
    "unit-factor": "pint's factor of a record's unit (a later record does not import pint)",
    "answer": "the whole answer of `uqdrill propagate`, `sensitivity`, `calibrate`, `map` or "
    "`advise` (what it printed and the files it wrote) for the same command line, input file "
    "contents and code: the same command again only replays it",
}

_EPILOG = """\
Examples:
  uqdrill cache info
  uqdrill cache fit --db nd.h5          # fit the surrogates of a database now
  uqdrill cache clear
"""


class _NoCache(argparse.Action):
    """``--no-cache``: the cache is switched off as soon as the option is parsed."""

    def __init__(self, option_strings: list[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=False, **kwargs)

    def __call__(self, parser: Any, namespace: Any, values: Any, option: Any = None) -> None:
        from uqdrill._cache import disable

        disable()
        setattr(namespace, self.dest, True)


def add_no_cache_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--no-cache`` to a UQ command: fit every surrogate afresh, read and keep nothing."""
    parser.add_argument(
        "--no-cache",
        action=_NoCache,
        help="fit every surrogate afresh: read nothing from the cache of fitted surrogates and "
        "store nothing in it (see `uqdrill cache`)",
    )


def add_fit_surrogates_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--fit-surrogates`` to ``uqdrill sweep``: fit the database's surrogates at the end."""
    parser.add_argument(
        "--fit-surrogates",
        action="store_true",
        help="when an N-D sweep finishes, fit the surrogates the UQ commands use into the "
        "cache of fitted surrogates (as `uqdrill cache fit --db OUT`), so the first "
        "propagate, sensitivity or map answers at once",
    )


def fit_after_sweep(path: Any, *, quiet: bool = False) -> None:
    """``--fit-surrogates``: fit the surrogates of the database just written (`fit_database`)."""
    import uqdrill._cache as _cache

    if _cache.cache_dir() is None:
        raise UsageError(
            "--fit-surrogates: the cache is off (UQDRILL_CACHE=off): nothing would be kept",
            "unset UQDRILL_CACHE or point it at a folder",
        )
    fitted = fit_database(path)
    if not quiet:
        print(f"fitted and cached {', '.join(fitted)} for {path} in {_cache.cache_dir()}")


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    parser = add_command(
        subparsers,
        "cache",
        help="see, clear or fill the cache of fitted surrogates",
        description="The cache of fitted surrogates (classifiers, Gaussian processes, PCEs, "
        "quantile models with their cross-validation): one entry per database content, QoI, "
        "method, settings and code version, in the user's cache folder ($UQDRILL_CACHE "
        "overrides it, 'off' switches it off). It also keeps answers that are deterministic "
        "functions of their inputs, keyed by a content hash of every input (database, law, "
        "grid, record, settings, the seed, the code): "
        + "; ".join(f"{k}: {v}" for k, v in CACHED_ANSWERS.items())
        + ". A repeated question is read back (the same numbers, the same file bytes); "
        "`--no-cache` on a command computes everything afresh.",
        epilog=_EPILOG,
    )
    parser.add_argument("action", choices=("info", "clear", "fit"), help="what to do")
    parser.add_argument(
        "--db",
        metavar="PATH.h5",
        help="sweep database whose surrogates `fit` fits now (default: none; `fit` needs it)",
    )
    parser.add_argument("--json", action="store_true", help="print `info` as JSON")
    parser.add_argument(
        "-q",
        "--quiet",
        action="store_true",
        help="no progress display (this command has none: accepted as on every command)",
    )
    parser.set_defaults(func=run)
    return parser


def _size(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024  # type: ignore[assignment]
    return f"{n} B"


def run(args: argparse.Namespace) -> int:
    import uqdrill._cache as _cache

    if args.action != "fit" and args.db:
        raise UsageError(f"--db is for `uqdrill cache fit`, not `{args.action}`", "drop --db")
    if args.action == "info":
        info = _cache.cache_info()
        if args.json:
            data = {
                "folder": None if info.folder is None else str(info.folder),
                "entries": info.entries,
                "bytes": info.bytes,
                "by_kind": info.by_kind,
                "content_hashes": info.hashes,
                "earlier_layout_files": info.legacy,
                "max_bytes": _cache.max_bytes(),
            }
            print(json.dumps(data, indent=2))
            return 0
        if info.folder is None:
            print("the cache is off (UQDRILL_CACHE=off): every surrogate is fitted afresh")
            return 0
        kinds = ", ".join(f"{k} {n}" for k, n in info.by_kind.items()) or "none"
        print(
            f"{info.folder}: {info.entries} entries: fitted surrogates and cached answers "
            f"({kinds}), {info.hashes} "
            f"database content hash(es), {info.legacy} file(s) of an earlier layout; "
            f"{_size(info.bytes)} in all, bounded by {_size(_cache.max_bytes())} "
            "(UQDRILL_CACHE_MAX; the least recently used entries go first)"
        )
        return 0
    if args.action == "clear":
        n = _cache.clear_cache()
        print(f"deleted {n} file(s) from {_cache.cache_dir() or 'the cache (it is off)'}")
        return 0
    if not args.db:
        raise UsageError("`uqdrill cache fit` needs --db", "e.g. uqdrill cache fit --db s.h5")
    if _cache.cache_dir() is None:
        raise UsageError(
            "the cache is off (UQDRILL_CACHE=off): nothing would be kept",
            "unset UQDRILL_CACHE or point it at a folder",
        )
    path = check_input_file(args.db, "--db", "sweep database")
    fitted = fit_database(path)
    print(f"fitted and cached {', '.join(fitted)} for {path} in {_cache.cache_dir()}")
    return 0


def fit_database(path: Any) -> list[str]:
    """Fit (into the cache) the surrogates the UQ commands ask of the database at ``path``:
    those of `uqdrill.uq.prefit` and, over two design axes, the stability map's."""
    from uqdrill.sweep import SweepDatabase, SweepError
    from uqdrill.uq import prefit

    try:
        db = SweepDatabase(path)
    except (SweepError, OSError) as exc:
        raise UsageError(
            f"--db: {describe(exc)}", "give a database written by `uqdrill sweep`"
        ) from exc
    if len(db) < 10 or db.space.dim < 2:
        raise CommandFailure(
            f"{path} has {len(db)} samples over {db.space.dim} axis/axes: its surrogates are "
            "fitted when a command needs them (an N-D surrogate needs >= 2 axes, >= 10 samples)",
            "run the command itself",
        )
    done = list(prefit(db))
    if sum(a.role == "design" for a in db.space.axes) >= 2 and db.space.uncertain:
        from uqdrill.maps import fit_map_models

        fit_map_models(db)
        done.append("the stability map's")
    return done
