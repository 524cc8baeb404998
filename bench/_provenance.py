"""Where a benchmark's figures come from: the provenance record every result file carries.

Every benchmark ends with `emit(result, seeds=...)`: it adds ``result["provenance"]`` (the git
commit and whether the work tree had changes, the CPU model, the cores the process may run on
and the machine's core count, the versions of Python, uqdrill, its compiled core and the
numerical packages, the seeds the benchmark used, the UTC date and the command), prints the
result as JSON, and writes it to ``out`` when given. A benchmark's figures without this record
cannot be compared with a later run's.

    from _provenance import emit  # bench/, the script's folder
    emit(result, seeds={"twin": 0}, out=args.json)
"""

from __future__ import annotations

import datetime as dt
import json
import os
import platform
import shlex
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

#: The distributions whose versions set a benchmark's numbers.
PACKAGES = ("uqdrill", "numpy", "scipy", "scikit-learn", "chaospy", "h5py", "SALib", "emcee")


def _git(*args: str) -> str | None:
    try:
        done = subprocess.run(
            ["git", *args], cwd=ROOT, capture_output=True, text=True, timeout=10, check=True
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip()


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what `platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    try:
        from uqdrill.simulation import build_info

        out["uqdrill core"] = build_info()
    except ImportError:  # the compiled core is not built: the benchmark says so itself
        out["uqdrill core"] = None
    return out


def provenance(
    seeds: dict[str, Any] | None = None, command: list[str] | None = None
) -> dict[str, Any]:
    """The provenance record of a benchmark run in this process (plain JSON data).

    ``seeds`` names every seed the benchmark used (``{}`` when it draws nothing at random);
    ``command`` is the benchmark's command line (default: this process's ``sys.argv``).
    """
    status = _git("status", "--porcelain", "--untracked-files=no")
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        usable = os.cpu_count()
    return {
        "git_commit": _git("rev-parse", "HEAD"),
        "git_dirty": None if status is None else bool(status),
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "cores_usable": usable,
        "load_average_1min": round(os.getloadavg()[0], 2),
        "versions": _versions(),
        "seeds": dict(seeds or {}),
        "date": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "command": shlex.join(["python", *(sys.argv if command is None else command)]),
    }


def emit(
    result: dict[str, Any],
    *,
    seeds: dict[str, Any] | None = None,
    out: str | Path | None = None,
    command: list[str] | None = None,
    indent: int = 2,
    sort_keys: bool = False,
) -> dict[str, Any]:
    """Add the provenance record to ``result``, print it as JSON and write it to ``out``.

    ``out`` defaults to ``$UQDRILL_BENCH_OUT``, which ``bench/run.py`` sets to the benchmark's
    result file.
    """
    if out is None:
        out = os.environ.get("UQDRILL_BENCH_OUT") or None
    result["provenance"] = provenance(seeds, command)
    text = json.dumps(result, indent=indent, sort_keys=sort_keys)
    print(text)
    if out is not None:
        Path(out).write_text(text + "\n")
    return result
