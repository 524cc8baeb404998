"""Write the checksum manifests of the shipped databases: ``data/<name>.sha256.json`` next to
each (`uqdrill.sweep.write_manifest`).

The databases' own pipelines (`map.py`, `nd_study.py`) rewrite their manifests after every
step that changes them; this script is for the others, the paper sweep above all (built by
``uqdrill sweep ... --out data/paper_sweep.h5``), and for all of them at once::

    python pipelines/manifests.py                 # every shipped database
    python pipelines/manifests.py data/paper_sweep.h5

A database that is damaged is refused (a manifest never vouches for damage).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the shipped databases: the package's sweep databases and the N-D study's direct runs
SHIPPED = (
    "paper_sweep.h5",
    "envelope_sweep.h5",
    "nd_sweep_adaptive.h5",
    "nd_direct_mc.h5",
    "jwell_sweep.h5",
)


def main(argv: list[str] | None = None) -> None:
    from uqdrill.sweep import write_manifest

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", type=Path, help="default: every shipped database")
    args = ap.parse_args(argv)
    for path in args.files or [ROOT / "data" / name for name in SHIPPED]:
        start = time.perf_counter()
        out = write_manifest(path)
        print(f"{out} ({time.perf_counter() - start:.1f} s)", flush=True)


if __name__ == "__main__":
    main()
