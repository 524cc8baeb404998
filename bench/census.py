"""The census of bad and hostile inputs (issue 19): every command, and the library's entry
points, fed inputs they must refuse, each checked for what a user would see.

    python bench/run.py census                     # -> bench/results_census.json

Each case is one command line (run in this process through `uqdrill.cli.main`, its output
captured) or one library call, with what it must do: ``refuse`` (a bad input: exit code 1 or 2
with an ``error:`` sentence, or a library error) or ``accept`` (an edge input that is valid).
A case is counted as

``silent_garbage``
    a bad input that ran to the end (exit 0, or a library call that returned) with no warning
    printed, or that started the work (ran into the time limit);
``bug_label``
    refused, but labelled "this is a bug" (or, for a library call, an exception that is not
    one of uqdrill's errors nor a ValueError, TypeError or OSError, e.g. KeyError);
``unbounded_allocation``
    the process's resident memory grew by more than `RSS_LIMIT` during the case (a watchdog
    stops it there) or a MemoryError;
``traceback``
    a Python traceback reached the user (an exception escaped `uqdrill.cli.main`, or the
    word "Traceback" in its output).

The other classes are informative: ``refused`` (with an ``error:`` line and a ``hint:``),
``refused_without_hint``, ``accepted`` (an ``accept`` case that ran), ``valid_refused`` (an
``accept`` case refused) and ``flagged`` (a bad input that ran and printed a warning). No case
runs heavy work: every bad input is refused or cheap, and every case has a time limit
(`TIME_LIMIT`); the shipped databases are only read.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import resource
import shutil
import signal
import sys
import tempfile
import threading
import time
import traceback
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import _provenance  # noqa: E402

#: Seconds a case may take before it is stopped (a refusal takes well under one).
TIME_LIMIT = 30.0
#: Growth of the resident memory during a case (bytes) that counts as unbounded.
RSS_LIMIT = 2 * 2**30
#: The counts that must be zero.
MUST_BE_ZERO = ("silent_garbage", "bug_label", "unbounded_allocation", "traceback")


class _Stop(BaseException):
    """Raised into the case by the time limit or the memory watchdog (escapes ``except
    Exception`` in the code under test)."""


@dataclass
class Case:
    command: str
    expect: str  # "refuse" or "accept"
    argv: list[str] | None = None
    call: Callable[[], Any] | None = None
    note: str = ""
    result: dict[str, Any] = field(default_factory=dict)


def _rss() -> int:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


class _Watch:
    """Time limit (SIGALRM) and memory watchdog (a thread that signals the main thread)."""

    def __init__(self) -> None:
        self.reason = ""
        self.peak = 0
        self._stop = threading.Event()

    def _handler(self, signum: int, frame: Any) -> None:
        raise _Stop(self.reason or "time limit")

    def __enter__(self) -> _Watch:
        self.base = _rss()
        self.peak = self.base
        signal.signal(signal.SIGALRM, self._handler)
        signal.signal(signal.SIGUSR1, self._handler)
        signal.setitimer(signal.ITIMER_REAL, TIME_LIMIT)
        main = threading.main_thread().ident
        assert main is not None

        def watch() -> None:
            while not self._stop.wait(0.05):
                rss = _rss()
                self.peak = max(self.peak, rss)
                if rss - self.base > RSS_LIMIT and not self.reason:
                    self.reason = "memory"
                    signal.pthread_kill(main, signal.SIGUSR1)

        self._thread = threading.Thread(target=watch, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        self._stop.set()
        self._thread.join()
        if not self.reason and exc[0] is _Stop:
            self.reason = "time limit"


def _run_cli(case: Case) -> dict[str, Any]:
    from uqdrill.cli import main

    out, err = io.StringIO(), io.StringIO()
    code: int | None = None
    escaped = ""
    watch = _Watch()
    start = time.perf_counter()
    try:
        with watch, contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(case.argv, answers=True)  # as the `uqdrill` command runs
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
            except _Stop:
                raise
            except BaseException as exc:  # noqa: BLE001 - a traceback the user would see
                if isinstance(exc, KeyboardInterrupt):
                    raise
                escaped = "".join(traceback.format_exception(exc))
    except _Stop:
        pass
    finally:
        import uqdrill._cache as _cache

        _cache._switch["off"] = False  # a case's --no-cache ends with it, as its process would
    return {
        "code": code,
        "stdout": out.getvalue(),
        "stderr": err.getvalue(),
        "escaped": escaped,
        "stopped": watch.reason,
        "seconds": time.perf_counter() - start,
        "rss_growth": watch.peak - watch.base,
    }


def _run_call(case: Case) -> dict[str, Any]:
    from uqdrill._errors import UqdrillError

    watch = _Watch()
    start = time.perf_counter()
    raised: BaseException | None = None
    try:
        with watch:
            try:
                assert case.call is not None
                case.call()
            except _Stop:
                raise
            except Exception as exc:  # noqa: BLE001 - classified below
                raised = exc
    except _Stop:
        pass
    known = isinstance(raised, UqdrillError | ValueError | TypeError | OSError) and not (
        isinstance(raised, UnicodeDecodeError | KeyError | IndexError)
    )
    return {
        "code": None if raised is None else (1 if known else -1),
        "stdout": "",
        "stderr": "" if raised is None else f"{type(raised).__name__}: {raised}",
        "escaped": "",
        "memory_error": isinstance(raised, MemoryError),
        "stopped": watch.reason,
        "seconds": time.perf_counter() - start,
        "rss_growth": watch.peak - watch.base,
    }


def classify(case: Case, r: dict[str, Any]) -> str:
    text = r["stdout"] + r["stderr"]
    if r["rss_growth"] > RSS_LIMIT or r["stopped"] == "memory" or r.get("memory_error"):
        return "unbounded_allocation"
    if r["stopped"] == "time limit":  # the work started on the input (and was stopped here)
        return "silent_garbage" if case.expect == "refuse" else "accepted"
    if r["escaped"] or "Traceback (most recent call last)" in text:
        return "traceback"
    if "this is a bug" in text or r["code"] == -1:
        return "bug_label"
    ran = r["code"] == 0 or (case.call is not None and r["code"] is None)
    if case.expect == "accept":
        return "accepted" if ran else "valid_refused"
    if ran:
        return "flagged" if "warning" in text.lower() else "silent_garbage"
    if case.call is not None:
        return "refused"
    said = r["stderr"]
    return "refused" if "error:" in said and "hint:" in said else "refused_without_hint"


# --------------------------------------------------------------------------- the inputs

NUMBER_BAD = ["-1", "nan", "inf", "-inf", "abc", "", "1e400", "1,5", "10 kg", "1e30", "0x10"]
COUNT_BAD = ["-1", "0", "1.5", "abc", "", "nan", "1e12", "99999999999999999999"]
PATH_BAD = ["missing", "folder", "empty", "binary", "text", "truncated_h5", "dangling"]


class Files:
    """The hostile files of the census, in a temporary folder."""

    def __init__(self, root: Path, data: Path) -> None:
        self.root = root
        self.paper = data / "paper_sweep.h5"
        self.envelope = data / "envelope_sweep.h5"
        root.mkdir(parents=True, exist_ok=True)
        (root / "folder").mkdir(exist_ok=True)
        self.write("empty", b"")
        self.write("binary", bytes(range(256)) * 16)
        self.write("text", b"this is not what the option asks for\n")
        self.write("truncated_h5", self.paper.read_bytes()[:4096])
        dangling = root / "dangling"
        if not dangling.is_symlink():
            dangling.symlink_to(root / "nowhere")
        self.write(
            "small.toml",
            b"[string]\nn_elements = 10\n[numerics]\nt_end = 2.0\n[analysis]\n"
            b"analysis_start = 0.0\n",
        )
        toml_full = self._saved_toml()
        self.write("truncated.toml", toml_full[: toml_full.index(b"[numerics]")])
        self.write("comment.toml", b"# nothing but a comment\n")
        self.write("empty_table.toml", b'[bit_torque]\nwob = "100 kN"\n[numerics]\n')
        self.write("unknown_key.toml", b"[bit_torque]\nwobble = 1\n")
        self.write("bad_unit.toml", b'[bit_torque]\nwob = "100 kg"\n')
        self.write("implausible.toml", b"[bit_torque]\nwob = 80\n")
        self.write("bad_syntax.toml", b"[bit_torque\nwob = 1\n")
        self.write("huge.toml", b"[numerics]\nt_end = 1e9\n")
        self.write("huge_mesh.toml", b"[string]\nn_elements = 100000000\n")
        self.write(
            "huge_sections.toml",
            b'[[string.sections]]\nname = "pipe"\nlength = 3000.0\nr_ext = 0.0635\n'
            b"r_int = 0.0543\ndensity = 7850.0\nyoungs_modulus = 2.1e11\n"
            b"shear_modulus = 8.1e10\nelement_length = 1e-6\n",
        )
        self.db_copy = root / "db_copy.h5"
        if not self.db_copy.exists():
            shutil.copy(self.paper, self.db_copy)
        header = "time [s],top_speed [rpm],top_torque [kN m]\n"
        rows = [f"{t * 0.1:.1f},{100 + (t % 7)},{5 + 0.1 * (t % 5)}\n" for t in range(400)]
        self.write("record.csv", (header + "".join(rows)).encode())
        self.write("reversed.csv", (header + "".join(reversed(rows))).encode())
        mixed = rows[:200] + rows[300:] + rows[200:300]
        self.write("out_of_order.csv", (header + "".join(mixed)).encode())
        self.write("repeated.csv", (header + "".join(rows + rows[-1:])).encode())
        self.write("nan.csv", (header + "".join(rows[:100]) + "10.05,nan,5\n").encode())
        self.write("short.csv", (header + "".join(rows[:10])).encode())
        self.write("no_units.csv", ("time,top_speed,top_torque\n" + "".join(rows)).encode())
        self.write(
            "wrong_unit.csv",
            ("time [s],top_speed [kg],top_torque [kN m]\n" + "".join(rows)).encode(),
        )
        self.write("missing_col.csv", ("time [s],top_speed [rpm]\n" + "0,1\n" * 50).encode())
        self.write("gap.csv", (header + "".join(rows[:100]) + "500,100,5\n").encode())
        self.write("text_cell.csv", (header + "".join(rows[:100]) + "10.05,fast,5\n").encode())
        self.write("a1_mm.csv", b"a1 [mm/s]\n3.0\n3.5\n2.9\n4.1\n3.3\n3.6\n")
        self.write("a1_kg.csv", b"a1 [kg]\n3.0\n3.5\n2.9\n4.1\n3.3\n3.6\n")
        self.write("const.csv", b"a1\n0.003\n0.003\n0.003\n0.003\n0.003\n0.003\n")
        self.write("few.csv", b"a1\n0.003\n0.004\n")
        self.write("words.csv", b"a1\nlow\nhigh\nmid\nlow\nhigh\n")
        stats = {"torque_mean": "5.2 kN m", "torque_std": "0.3 kN m"}
        self.json("stats.json", {"statistics": stats})
        self.json("neg_std.json", {"statistics": {**stats, "torque_std": "-0.3 kN m"}})
        self.json("neg_sd.json", {"statistics": {"torque_mean": {"value": 5200, "sd": -10}}})
        self.json("unknown_stat.json", {"statistics": {"bogus": 1.0}})
        self.json("no_stats.json", {"statistics": {}})
        self.json("not_object.json", [1, 2, 3])
        self.json("bad_duration.json", {"statistics": stats, "duration": "long"})
        self.json("bad_white.json", {"statistics": stats, "white_sd": {"top_torque": -1}})
        self.json("bad_flag.json", {"statistics": stats, "stick_slip": "maybe"})
        self.json("wrong_unit.json", {"statistics": {"torque_mean": "5 kg"}})
        self.write("invalid.json", b'{"statistics": {"torque_mean": ')
        self.damaged_space = root / "damaged_space.h5"
        if not self.damaged_space.exists():
            import h5py

            shutil.copy(self.envelope, self.damaged_space)
            with h5py.File(self.damaged_space, "r+") as fh:
                fh.attrs["space"] = '{"axes": [{"name": "a1", "path"'

    def write(self, name: str, data: bytes) -> Path:
        path = self.root / name
        path.write_bytes(data)
        return path

    def json(self, name: str, obj: Any) -> Path:
        return self.write(name, json.dumps(obj).encode())

    def _saved_toml(self) -> bytes:
        from uqdrill.params import paper_parameters, save_toml

        path = self.root / "saved.toml"
        save_toml(paper_parameters(), path)
        return path.read_bytes()

    def __getitem__(self, name: str) -> str:
        return str(self.root / name)

    def out(self, name: str) -> str:
        """A fresh output path."""
        out = self.root / "out"
        out.mkdir(exist_ok=True)
        return str(out / name)


LAW = "a1=lognormal:mean=3.429e-3,variance=7.9474e-7"
LAW_BAD = [
    "a1",
    "a1=",
    "a1=lognormal",
    "a1=lognormal:",
    "a1=lognormal:mean=3e-3",
    "a1=lognormal:mean=3e-3,variance=-1e-7",
    "a1=lognormal:mean=3e-3,variance=0",
    "a1=lognormal:mean=3e-3,variance=1e-300",
    "a1=lognormal:mean=3e-3,std=1e-200",
    "a1=lognormal:mean=-3e-3,variance=1e-7",
    "a1=lognormal:mean=nan,variance=1e-7",
    "a1=lognormal:mean=3e-3,variance=inf",
    "a1=gamma:mean=3e-3,std=-1",
    "a1=uniform:lo=5e-3,hi=2e-3",
    "a1=uniform:lo=2e-3,hi=2e-3",
    "a1=uniform:lo=1e-3,hi=1.0000000000000002e-3",
    "a1=uniform:mean=3e-3,variance=1e-300",
    "a1=cauchy:mean=3e-3,variance=1e-7",
    "a1=normal:mean=3e-3,variance=1e-7,std=1e-3",
    "a1=normal:mean=3 kg,std=1 kg",
    "a1=normal:mean=3e-3,mean=4e-3,std=1e-3",
    "bogus=lognormal:mean=3e-3,variance=1e-7",
    "a1=samples:{missing}",
    "a1=samples:{binary}",
    "a1=samples:{empty}",
    "a1=samples:{const}",
    "a1=samples:{few}",
    "a1=samples:{words}",
    "a1=samples:{a1_kg}",
    "a1=samples:{a1_mm}#nosuchcolumn",
]


def _law_texts(f: Files) -> list[str]:
    names = {
        "missing": f["missing"],
        "binary": f["binary"],
        "empty": f["empty"],
        "const": f["const.csv"],
        "few": f["few.csv"],
        "words": f["words.csv"],
        "a1_kg": f["a1_kg.csv"],
        "a1_mm": f["a1_mm.csv"],
    }
    return [t.format(**names) for t in LAW_BAD]


def cli_cases(f: Files) -> list[Case]:
    cases: list[Case] = []

    def add(command: str, argv: list[str], expect: str = "refuse", note: str = "") -> None:
        cases.append(Case(command, expect, argv=argv, note=note))

    # top level
    add("uqdrill", [])
    add("uqdrill", ["nosuchcommand"])
    add("uqdrill", ["--version"], "accept")
    add("uqdrill", ["--bogus-flag"])

    # simulate: every value option with bad values, bad parameter files and outputs
    sim = ["simulate", "--params", f["small.toml"], "-q"]
    k = 0

    def sim_out() -> list[str]:
        nonlocal k
        k += 1
        return ["--out", f.out(f"sim{k}.h5")]

    add("simulate", [*sim, *sim_out()], "accept", "the small case")
    for option in ("--a1", "--wob", "--rpm", "--t-end", "--analysis-start"):
        for value in NUMBER_BAD:
            add("simulate", [*sim, *sim_out(), f"{option}={value}"])
    for name in (*PATH_BAD, "truncated.toml", "comment.toml", "empty_table.toml"):
        add("simulate", ["simulate", "--params", f[name], "-q", *sim_out()])
    for name in ("unknown_key.toml", "bad_unit.toml", "implausible.toml", "bad_syntax.toml"):
        add("simulate", ["simulate", "--params", f[name], "-q", *sim_out()])
    add("simulate", ["simulate", "--params", f["huge.toml"], "-q", *sim_out()])
    add("simulate", ["simulate", "--params", f["huge_mesh.toml"], "-q", *sim_out()])
    add("simulate", ["simulate", "--params", f["huge_sections.toml"], "-q", *sim_out()])
    add("simulate", ["simulate", "--t-end", "1e9", "-q", *sim_out()], note="issue 19 s3")
    for out in (f["folder"], f["binary"] + "/x.h5", f.out("r.txt"), f.out("r"), f["db_copy.h5"]):
        add("simulate", [*sim, "--out", out])
    add("simulate", [*sim, "--out", f.out("r.csv")], "accept", "a CSV of the channels")
    add("simulate", [*sim, *sim_out(), "--plot", f["folder"]])
    add("simulate", [*sim, *sim_out(), "--plot", f.out("fig.bmp")])

    # sweep
    sweep = ["sweep", "--params", f["small.toml"], "-q", "--executor", "serial"]

    def sweep_out() -> list[str]:
        nonlocal k
        k += 1
        return ["--out", f.out(f"sweep{k}.h5")]

    add("sweep", [*sweep, "--a1", "3e-3:4e-3:2", *sweep_out()], "accept", "two small runs")
    for value in (
        "",
        "3e-3",
        "3e-3:4e-3",
        "4e-3:3e-3:2",
        "3e-3:4e-3:0",
        "3e-3:4e-3:-2",
        "3e-3:4e-3:abc",
        "-1:4e-3:2",
        "nan:4e-3:2",
        "3e-3:4e-3:1e12",
        "3 kg:4 kg:2",
        "3e-3:4e-3:2:5",
        "1:2:3",
    ):
        add("sweep", [*sweep, f"--a1={value}", *sweep_out()])
    for axis in (
        "a1",
        "a1=",
        "a1=1e-3",
        "a1=2e-3:1e-3",
        "bogus=1:2",
        "a1=1e-3:8e-3:cubic",
        "a1=0:8e-3:log",
        "wob=1kg:2kg",
        "string.n_elements=10:20",
        "a1=nan:1",
    ):
        add("sweep", [*sweep, "--axis", axis, "--design", "sobol:4", *sweep_out()])
    ax = ["--axis", "a1=1e-3:8e-3", "--axis", "wob=80kN:120kN:design"]
    for design in (
        "",
        "sobol",
        "sobol:3",
        "sobol:0",
        "sobol:-4",
        "grid:1000000,1000000",
        "grid:2,2,2",
        "random:10",
        "lhs:abc",
        "sparse:-1",
        "halton:1e12",
    ):
        add("sweep", [*sweep, *ax, "--design", design, *sweep_out()])
    add("sweep", [*sweep, *ax, "--design", "grid:1", *sweep_out()], "accept", "axis midpoints")
    add("sweep", [*sweep, *ax, *sweep_out()], note="--axis without --design")
    for option in ("--workers", "--max-refine"):
        for value in COUNT_BAD:
            if option == "--max-refine" and value in ("0", "1e12", "99999999999999999999"):
                continue  # no refinement, or a large cap on it: valid
            if option == "--workers" and value in ("1e12", "99999999999999999999"):
                continue  # capped at the cores, and said so: valid
            extra = ["--refine"] if option == "--max-refine" else []
            add("sweep", [*sweep, "--a1", "3e-3:4e-3:2", *extra, f"{option}={value}", *sweep_out()])
    for option in ("--t-end", "--analysis-start", "--a1-tol"):
        for value in NUMBER_BAD:
            if option == "--a1-tol" and value == "1e30":
                continue  # a bracket already narrower: nothing to refine, and said so
            extra = ["--refine"] if option == "--a1-tol" else []
            add("sweep", [*sweep, "--a1", "3e-3:4e-3:2", *extra, f"{option}={value}", *sweep_out()])
    for value in ("-1", "abc", "1.5"):
        add("sweep", [*sweep, *ax, "--design", "sobol:4", f"--seed={value}", *sweep_out()])
    for name in (*PATH_BAD, "truncated.toml", "comment.toml", "huge.toml", "huge_mesh.toml"):
        add("sweep", ["sweep", "--params", f[name], "-q", "--a1", "3e-3:4e-3:2", *sweep_out()])
    for out in (f["folder"], f["binary"], f["text"], f.out("db.csv"), f["dangling"]):
        add("sweep", [*sweep, "--a1", "3e-3:4e-3:2", "--out", out])
    add("sweep", [*sweep, "--a1", "3e-3:4e-3:2", "--store", "bogus", *sweep_out()])
    add("sweep", [*sweep, "--a1", "3e-3:4e-3:2", "--refine", "bogus:4", *sweep_out()])
    add("sweep", [*sweep, "--a1", "3e-3:4e-3:2", "--executor", "bogus", *sweep_out()])

    # propagate
    prop = ["propagate", "--db", str(f.paper), "-q"]
    add("propagate", ["propagate", "--synthetic", "50", "-q"], "accept", "synthetic sweep")
    for text in _law_texts(f):
        add("propagate", [*prop, "--law", text])
    for option, values in (
        ("--nodes", COUNT_BAD),
        ("--mass-tol", ["-1", "2", "nan", "abc", ""]),
        ("--mean", NUMBER_BAD),
        ("--variance", ["-1", "0", "nan", "inf", "abc", "", "1e-300"]),
        ("--std", ["-1", "0", "nan", "abc", ""]),
        ("--synthetic", COUNT_BAD),
    ):
        for value in values:
            if option == "--synthetic":
                add("propagate", ["propagate", f"--synthetic={value}", "-q"])
            elif option in ("--mean", "--variance", "--std"):
                add("propagate", [*prop, "--dist", "lognormal", f"{option}={value}"])
            else:
                add("propagate", [*prop, "--law", LAW, "--method", "gp", f"{option}={value}"])
    add(
        "propagate",
        [*prop, "--law", LAW, "--method", "gp", "--nodes", "10000000000"],
        note="issue 19 s3",
    )
    add("propagate", [*prop, "--law", LAW, "--qoi", "bogus"])
    add("propagate", [*prop, "--law", LAW, "--method", "bogus"])
    add("propagate", [*prop, "--law", LAW, "--at", "wob=100kN"])
    add("propagate", [*prop, "--law", LAW, "--at", "a1=3e-3"])
    add("propagate", [*prop, "--law", LAW, "--correlation", "a1,a1=0.5"])
    add("propagate", [*prop, "--law", LAW, "--law", LAW])
    add("propagate", [*prop, "--law", LAW, "--dist", "lognormal"])
    env = ["propagate", "--db", str(f.envelope), "-q"]
    add("propagate", [*env, "--law", LAW], note="design axes not fixed")
    add("propagate", [*env, "--law", LAW, "--at", "wob=100kN", "--at", "rpm=1000000rpm"])
    add("propagate", [*env, "--law", LAW, "--at", "wob=100kg", "--at", "rpm=100rpm"])
    add(
        "propagate",
        [*env, "--law", LAW, "--at", "wob=100kN", "--at", "rpm=100rpm", "--method", "interpolate"],
    )
    add(
        "propagate",
        [
            *env,
            "--law",
            LAW,
            "--at",
            "wob=100kN",
            "--at",
            "rpm=100rpm",
            "--correlation",
            "a1,wob=2",
        ],
    )
    for name in (*PATH_BAD, "record.csv"):
        add("propagate", ["propagate", "--db", f[name], "--law", LAW, "-q"])
    add("propagate", ["propagate", "--db", str(f.damaged_space), "--law", LAW, "-q"])
    for out in (f["folder"], f.out("law.bmp"), f["binary"] + "/law.csv"):
        add("propagate", [*prop, "--law", LAW, "--out", out])
    add("propagate", [*prop, "--law", LAW, "--plot", f.out("law.bmp")])

    # sensitivity
    sens = [
        "sensitivity",
        "--db",
        str(f.envelope),
        "-q",
        "--at",
        "wob=100kN",
        "--at",
        "rpm=100rpm",
        "--qoi",
        "ssi",
    ]
    for value in (*COUNT_BAD, "100", "1099511627776"):
        add("sensitivity", [*sens, "--law", LAW, f"-n={value}"])
    for text in _law_texts(f)[:16]:
        add("sensitivity", [*sens, "--law", text])
    add("sensitivity", [*sens[:-2], "--law", LAW, "--qoi", "bogus"])
    add("sensitivity", [*sens[:-2], "--law", LAW, "--qoi", "bit_speed"])
    add("sensitivity", ["sensitivity", "--db", str(f.envelope), "--law", LAW, "--qoi", "ssi"])
    add("sensitivity", [*sens, "--law", LAW, "--method", "bogus"])
    add("sensitivity", [*sens, "--law", LAW, "--out", f.out("s.bmp")])
    for name in PATH_BAD:
        add("sensitivity", ["sensitivity", "--db", f[name], "--law", LAW, "--qoi", "ssi"])

    # calibrate
    def cal(*extra: str, source: tuple[str, str] = ("--record", f["record.csv"])) -> list[str]:
        nonlocal k
        k += 1
        return [
            "calibrate",
            "--db",
            str(f.paper),
            *source,
            "--out",
            f.out(f"cal{k}"),
            "--walkers",
            "8",
            "--steps",
            "100",
            "--no-predictive",
            "-q",
            *extra,
        ]

    for option in ("--walkers", "--steps"):
        for value in (*COUNT_BAD, "3", "99"):
            add("calibrate", cal(f"{option}={value}"))
    add("calibrate", cal("--walkers", "100000000"), note="issue 19 s3")
    add("calibrate", cal("--steps", "10000000000"))
    for value in ("", "20", "20:", "100:20", "abc:def", "-5:10", "1e9:1e10", "20,100"):
        add("calibrate", cal(f"--window={value}"))
    for option in ("--dt", "--max-gap"):
        for value in ("-1", "0", "nan", "abc", "", "1e30"):
            add("calibrate", cal(f"{option}={value}"))
    for value in (
        "torque",
        "torque=",
        "torque=abc",
        "torque=-5%",
        "bogus=5%",
        "white_torque=-100 N m",
        "torque=5 kg",
    ):
        add("calibrate", cal("--noise", value))
    for value in ("bogus", "torque_mean,bogus", ",", "period,period"):
        add("calibrate", cal(f"--statistics={value}"), note="issue 19 s4: KeyError")
    for value in ("top_torque", "top_torque=", "bogus=kN m", "top_torque=kg"):
        add("calibrate", cal("--units", value))
    for value in (
        "a1=lognormal:mean=3e-3,variance=-1e-7",
        "a1=uniform:lo=1,hi=2",
        "a1=uniform:lo=2e-3,hi=2e-3",
        "a5=uniform:lo=1,hi=2",
        "nonsense",
    ):
        add("calibrate", cal("--prior", value))
    add("calibrate", cal("--at", "wob=100kN"))
    add("calibrate", cal("--infer", "a1,a5"))
    add("calibrate", cal("--stick-slip", "maybe"))
    for name in (
        *PATH_BAD,
        "reversed.csv",
        "out_of_order.csv",
        "repeated.csv",
        "nan.csv",
        "short.csv",
        "no_units.csv",
        "wrong_unit.csv",
        "missing_col.csv",
        "gap.csv",
        "text_cell.csv",
    ):
        add("calibrate", cal(source=("--record", f[name])))
    for name in (
        *PATH_BAD,
        "neg_std.json",
        "neg_sd.json",
        "unknown_stat.json",
        "no_stats.json",
        "not_object.json",
        "bad_duration.json",
        "bad_white.json",
        "bad_flag.json",
        "wrong_unit.json",
        "invalid.json",
    ):
        add("calibrate", cal(source=("--stats", f[name])))
    for name in ("truncated.toml", "comment.toml", "binary", "bad_syntax.toml"):
        add("calibrate", cal("--record-params", f[name]))
    add(
        "calibrate",
        [
            "calibrate",
            "--db",
            str(f.paper),
            "--record",
            f["record.csv"],
            "--out",
            f["binary"] + "/cal",
            "-q",
        ],
    )
    add(
        "calibrate",
        [
            "calibrate",
            "--db",
            str(f.damaged_space),
            "--record",
            f["record.csv"],
            "--out",
            f.out("cal_d"),
            "-q",
        ],
    )
    for name in PATH_BAD:
        add(
            "calibrate",
            [
                "calibrate",
                "--db",
                f[name],
                "--record",
                f["record.csv"],
                "--out",
                f.out("cal_x"),
                "-q",
            ],
        )

    # map
    def mp(*extra: str) -> list[str]:
        nonlocal k
        k += 1
        return [
            "map",
            "--db",
            str(f.envelope),
            "--law",
            LAW,
            "--out",
            f.out(f"map{k}"),
            "-q",
            *extra,
        ]

    add(
        "map",
        mp("--wob", "60kN:140kN:1000000", "--rpm", "60rpm:160rpm:1000000"),
        note="issue 19 s3",
    )
    for value in (
        "",
        "60kN",
        "60kN:140kN",
        "140kN:60kN:10",
        "60kN:140kN:1",
        "60kN:140kN:0",
        "60kN:140kN:-5",
        "60kN:140kN:abc",
        "60kg:140kg:10",
        "1N:1e9N:10",
        "60kN:140kN:10:3",
        "nan:140kN:10",
        "60kN:140kN:1e12",
    ):
        add("map", mp(f"--wob={value}"))
        add("map", mp(f"--rpm={value.replace('kN', 'rpm').replace('kg', 'kg')}"))
    for value in ("bogus=1:2:3", "a1=1e-3:5e-3:10", "rpm=60rpm:160rpm"):
        add("map", mp("--grid", value))
    for value in ("-0.1", "1.5", "nan", "abc", ""):
        add("map", mp(f"--risk={value}"))
    for value in (*COUNT_BAD, "3", "1000000000"):
        add("map", mp(f"--nodes={value}"))
    for text in _law_texts(f)[:12]:
        add("map", ["map", "--db", str(f.envelope), "--law", text, "--out", f.out("m_l"), "-q"])
    add("map", mp("--at", "wob=100kN"))
    add("map", mp("--at", "bogus=1"))
    add("map", ["map", "--db", str(f.envelope), "--out", f.out("m_nolaw"), "-q"])
    add("map", ["map", "--db", str(f.paper), "--law", LAW, "--out", f.out("m_1d"), "-q"])
    for out in (f["binary"], f["text"], f["binary"] + "/m"):
        add("map", ["map", "--db", str(f.envelope), "--law", LAW, "--out", out, "-q"])
    for name in PATH_BAD:
        add("map", ["map", "--db", f[name], "--law", LAW, "--out", f.out("m_db"), "-q"])
    add("map", ["map", "--db", str(f.damaged_space), "--law", LAW, "--out", f.out("m_ds"), "-q"])

    # advise (when the command exists)
    from uqdrill.cli import build_parser

    if "advise" in build_parser()._subparsers._group_actions[0].choices:  # type: ignore[union-attr]

        def adv(*extra: str, record: str = f["record.csv"]) -> list[str]:
            nonlocal k
            k += 1
            return [
                "advise",
                "--db",
                str(f.envelope),
                "--record",
                record,
                "--wob",
                "100kN",
                "--rpm",
                "120",
                "--out",
                f.out(f"adv{k}"),
                "-q",
                *extra,
            ]

        for option in ("--wob", "--rpm", "--max-torque", "--min-rpm", "--max-rpm"):
            for value in ("-1", "nan", "abc", "", "1e30", "10 kg"):
                if value == "1e30" and option in ("--max-torque", "--max-rpm"):
                    continue  # no limit: valid (and the whole advice, minutes of work)
                add("advise", [*adv(), f"{option}={value}"])
        for value in ("-0.1", "1.5", "nan", "abc"):
            add("advise", adv(f"--risk={value}"))
        for option in ("--walkers", "--steps"):
            for value in ("-1", "0", "abc", "100000000000"):
                add("advise", adv(f"{option}={value}"))
        for name in (
            *PATH_BAD,
            "reversed.csv",
            "out_of_order.csv",
            "nan.csv",
            "short.csv",
            "wrong_unit.csv",
            "missing_col.csv",
        ):
            add("advise", adv(record=f[name]))
        for name in PATH_BAD:
            add(
                "advise",
                [
                    "advise",
                    "--db",
                    f[name],
                    "--record",
                    f["record.csv"],
                    "--wob",
                    "100kN",
                    "--rpm",
                    "120",
                    "--out",
                    f.out("adv_db"),
                    "-q",
                ],
            )

    # reproduce and params
    for name in PATH_BAD:
        add("reproduce", ["reproduce", "--db", f[name], "--out", f.out("rep"), "-q"])
        add("reproduce", ["reproduce", "--accuracy-report", f[name], "--out", f.out("rep"), "-q"])
    add("reproduce", ["reproduce", "--out", f["binary"] + "/rep", "-q"])
    add("params", ["params"])
    add("params", ["params", "--template", "--out", f.out("t.toml")], "accept")
    for out in (f["folder"], f.out("t.json"), f["binary"] + "/t.toml"):
        add("params", ["params", "--template", "--out", out])
    return cases


def library_cases(f: Files) -> list[Case]:
    """Library entry points with inputs they must refuse (a Python user's view)."""
    import numpy as np

    from uqdrill.calibrate import SurfaceRecord, read_record, read_statistics_json
    from uqdrill.params import load_toml, paper_parameters
    from uqdrill.simulation import simulate
    from uqdrill.space import Axis, ParameterSpace
    from uqdrill.uq import SyntheticSweep, parse_marginal, propagate
    from uqdrill.uq.distributions import gamma_from_moments, lognormal_from_moments

    cases: list[Case] = []

    def add(command: str, call: Callable[[], Any], expect: str = "refuse", note: str = "") -> None:
        cases.append(Case(command, expect, call=call, note=note))

    for units in ("kg", "mm/s", "rpm", "N", "bogus unit"):
        add(
            "space.Axis",
            lambda u=units: Axis(name="a1", path="bit_torque.a1", lo=1e-3, hi=6e-3, units=u),
        )
    for text in ("", "{", "[1]", "null", '{"axes": [{"name": "a1"}]}', '{"axes": 5}'):
        add("space.from_json", lambda t=text: ParameterSpace.from_json(t))
    t = np.arange(100.0)
    for times in (t[::-1], np.r_[t[:50], t[80:], t[50:80]], np.r_[t, 5.0], np.r_[t[:10]]):
        add(
            "calibrate.SurfaceRecord",
            lambda x=times: SurfaceRecord.from_arrays(x, np.ones(x.size), np.ones(x.size)),
        )
    for name in ("binary", "empty", "reversed.csv", "out_of_order.csv", "folder"):
        add("calibrate.read_record", lambda n=name: read_record(f[n]))
    for name in ("neg_std.json", "neg_sd.json", "binary", "invalid.json", "bad_duration.json"):
        add("calibrate.read_statistics_json", lambda n=name: read_statistics_json(f[n]))
    for name in ("empty", "comment.toml", "truncated.toml", "empty_table.toml", "binary"):
        add("params.load_toml", lambda n=name: load_toml(f[n]))
    for spec in [s.split("=", 1)[1] for s in _law_texts(f) if s.startswith("a1=")]:
        add("uq.parse_marginal", lambda s=spec: parse_marginal(s, field="bit_torque.a1"))
    add(
        "uq.parse_marginal",
        lambda: parse_marginal(f"samples:{f['a1_mm.csv']}"),
        note="a unit without a known field",
    )
    for mean, var in ((3e-3, -1e-7), (3e-3, 0.0), (-3e-3, 1e-7), (math.nan, 1e-7)):
        add("uq.lognormal_from_moments", lambda m=mean, v=var: lognormal_from_moments(m, v))
        add("uq.gamma_from_moments", lambda m=mean, v=var: gamma_from_moments(m, v))
    syn = SyntheticSweep(np.linspace(1e-3, 9e-3, 20))
    law = lognormal_from_moments(3.429e-3, 7.9474e-7)
    for n in (10**12, -5, 0):
        add("uq.propagate", lambda n=n: propagate(syn, law, "ssi", "gp", n_draws=n))
    add("params.replace", lambda: paper_parameters().replace(string={"n_elements": 10**8}))
    long = paper_parameters().replace(numerics={"t_end": 1e9})
    add("simulation.simulate", lambda: simulate(long))
    return cases


def run(cases: list[Case]) -> dict[str, Any]:
    counts: Counter[str] = Counter()
    by_command: dict[str, Counter[str]] = {}
    problems = []
    for i, case in enumerate(cases):
        r = _run_cli(case) if case.argv is not None else _run_call(case)
        kind = classify(case, r)
        counts[kind] += 1
        by_command.setdefault(case.command, Counter())[kind] += 1
        first = (r["stderr"].strip().splitlines() or [""])[-2:] if r["stderr"] else []
        row = {
            "case": i,
            "command": case.command,
            "input": case.argv if case.argv is not None else case.note or "library call",
            "expect": case.expect,
            "class": kind,
            "exit_code": r["code"],
            "seconds": round(r["seconds"], 3),
            "rss_growth_mib": round(r["rss_growth"] / 2**20, 1),
            "said": first,
        }
        if case.note:
            row["note"] = case.note
        if kind in MUST_BE_ZERO or kind in ("refused_without_hint", "valid_refused"):
            problems.append(row)
        print(
            f"[{i + 1}/{len(cases)}] {kind:22s} {r['seconds']:6.2f} s  {case.command} "
            f"{' '.join(case.argv[1:]) if case.argv else case.note}"[:160],
            file=sys.stderr,
        )
    return {
        "n_cases": len(cases),
        "n_cli": sum(c.argv is not None for c in cases),
        "n_library": sum(c.call is not None for c in cases),
        "counts": {
            k: counts.get(k, 0)
            for k in (
                *MUST_BE_ZERO,
                "refused",
                "refused_without_hint",
                "flagged",
                "accepted",
                "valid_refused",
            )
        },
        "by_command": {c: dict(v) for c, v in sorted(by_command.items())},
        "problems": problems,
        "time_limit_s": TIME_LIMIT,
        "rss_limit_bytes": RSS_LIMIT,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(HERE.parent / "data"), help="the shipped databases")
    ap.add_argument("--only", help="run the cases of this command only (a quick look)")
    args = ap.parse_args(argv)
    os.environ.setdefault("UQDRILL_PROGRESS", "0")
    with tempfile.TemporaryDirectory(prefix="uqdrill-census-") as tmp:
        files = Files(Path(tmp), Path(args.data))
        cases = cli_cases(files) + library_cases(files)
        if args.only:
            cases = [c for c in cases if c.command == args.only]
        cwd = os.getcwd()
        os.chdir(tmp)  # nothing written into the checkout
        try:
            start = time.perf_counter()
            result = run(cases)
        finally:
            os.chdir(cwd)
    result["wall_time_s"] = round(time.perf_counter() - start, 1)
    result["max_rss_mib"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    _provenance.emit(result, seeds={}, out=None if args.only else None)
    return 0 if all(result["counts"][k] == 0 for k in MUST_BE_ZERO) else 1


if __name__ == "__main__":
    sys.exit(main())
