"""The shipped pre-fits ``data/<database>.fit.json``: the fitted kernels of what the commands fit.

    python pipelines/prefit.py [--db data/envelope_sweep.h5 ...]   # default: the three N-D ones

For each database, the surrogates are fitted afresh (an empty cache folder, any existing
pre-fit ignored) under `uqdrill.uq._prefit.recording`, and the kernels every fit chose are
written next to the database, keyed by its content hash, what selects each fit and the digest
of the code that fits it (`uqdrill.uq._prefit`). What is fitted:

- every database: the surrogates `uqdrill.uq.prefit` fits by default but the stick-duration
  law (the regime flags, the SSI, the mean bit speed, the pooled bit speed), and the ROP and
  peak top-drive torque (`uqdrill advise` predicts them);
- ``data/envelope_sweep.h5`` besides: what ``uqdrill calibrate`` fits from the summary
  statistics of one of its samples without their record (`CALIBRATE_INDEX`, as
  ``bench/uq_commands.py``) and what ``uqdrill advise`` fits for ``data/advise_record.csv``
  (`ADVISE`, as ``bench/advise_time.py``): the calibration's summary surrogates over the
  windows those two inputs select (another record length selects another window, fitted as
  usual). Both commands are run in full, into a temporary folder.

Declared inputs: the databases, ``data/advise_record.csv``. Outputs: ``data/<database>.fit.json``.
A first command then conditions on the stored kernels instead of optimising them, with the same
numbers; an edit of the fitting code makes the entries stale (``tests/audit/test_audit_prefit.py``
fails: rerun this script).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
ENVELOPE = DATA / "envelope_sweep.h5"
DEFAULT_DBS = (ENVELOPE, DATA / "nd_sweep_adaptive.h5", DATA / "jwell_sweep.h5")
#: The envelope sample whose summary statistics the calibration is given (bench/uq_commands.py).
CALIBRATE_INDEX = 200
#: ``uqdrill advise``'s arguments but ``--out`` (bench/advise_time.py).
ADVISE = (
    *("--record", str(DATA / "advise_record.csv")),
    *("--columns", "time=Time,top_speed=RPM,top_torque=TQ"),
    *("--wob", "100kN", "--rpm", "100", "--risk", "0.1", "--quiet"),
)
#: Scalar QoIs fitted besides `uqdrill.uq._propagate_nd.PREFIT_QOIS`.
EXTRA_QOIS = ("rop", "peak_top_torque")


def _calibrate_args(db_path: Path, folder: Path) -> list[str]:
    """``uqdrill calibrate`` from the statistics of sample `CALIBRATE_INDEX`, at its point."""
    from uqdrill.calibrate import DEFAULT_STATISTICS
    from uqdrill.calibrate._stats import database_statistics
    from uqdrill.sweep import SweepDatabase

    db = SweepDatabase(db_path)
    values = database_statistics(db, DEFAULT_STATISTICS)[CALIBRATE_INDEX]
    stick = bool(db.derived("stick_slip")[CALIBRATE_INDEX])
    stats = {n: float(v) for n, v in zip(DEFAULT_STATISTICS, values, strict=True) if v == v}
    path = folder / "stats.json"
    path.write_text(json.dumps({"statistics": stats, "stick_slip": stick}))
    point = dict(zip(db.space.names, db.points[CALIBRATE_INDEX], strict=True))
    rpm = point["omega_target"] * 60.0 / (2.0 * math.pi)
    return [
        *("calibrate", "--db", str(db_path), "--stats", str(path)),
        *("--at", f"wob={point['wob'] / 1e3:.6g}kN", "--at", f"rpm={rpm:.6g}rpm"),
        *("--prior", "a1=uniform:lo=1e-3,hi=8e-3", "--out", str(folder / "cal")),
    ]


def build(db_path: Path) -> Path:
    """Fit what the commands fit on ``db_path`` afresh and write its pre-fit."""
    from uqdrill.cli import main as cli
    from uqdrill.sweep import SweepDatabase
    from uqdrill.uq import PooledChannel, prefit
    from uqdrill.uq._prefit import prefit_path, recording, write_prefit
    from uqdrill.uq._propagate_nd import PREFIT_QOIS

    db = SweepDatabase(db_path)
    with tempfile.TemporaryDirectory(prefix="uqdrill-prefit-") as tmp:
        folder = Path(tmp)
        os.environ["UQDRILL_CACHE"] = str(folder / "cache")  # every surrogate fitted
        with recording() as entries:
            prefit(db, [*PREFIT_QOIS, *EXTRA_QOIS, PooledChannel("bit_speed")])
            if db_path.resolve() == ENVELOPE.resolve():
                for words in (
                    _calibrate_args(db_path, folder),
                    ["advise", *ADVISE, "--out", str(folder / "advise")],
                ):
                    if cli(words) not in (0, None):
                        raise SystemExit(f"uqdrill {' '.join(words)} failed")
        mine = {k: v for path, e in entries.items() for k, v in e.items() if path == str(db.path)}
    out = prefit_path(db)
    assert out is not None
    return write_prefit(db, mine, out)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--db", type=Path, nargs="+", default=list(DEFAULT_DBS))
    args = ap.parse_args(argv)
    for path in args.db:
        t0 = time.perf_counter()
        out = build(path)
        n = len(json.loads(out.read_text())["fits"])
        print(f"wrote {out} ({n} fits, {time.perf_counter() - t0:.0f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()
