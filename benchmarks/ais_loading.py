"""Time of loading and cleaning AIS reports (colav.data.ais).

Usage: python benchmarks/ais_loading.py [--copies 6] [--repeat 5]

Writes the shipped MarineCadastre sample ``--copies`` times into one CSV (6 copies = 5,832
reports), then prints the best of ``--repeat`` wall times of ``load_ais`` + ``clean_tracks``.
"""

from __future__ import annotations

import argparse
import csv
import tempfile
import time
from pathlib import Path

from colav.data.ais import clean_tracks, load_ais, sample_file


def run(copies: int = 6, repeat: int = 5) -> dict:
    with open(sample_file("marinecadastre"), newline="") as fh:
        rows = list(csv.reader(fh))
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "big.csv"
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(rows[0])
            w.writerows(rows[1:] * copies)
        best = float("inf")
        for _ in range(repeat):
            t = time.perf_counter()
            rep = load_ais(path)
            clean_tracks(rep)
            best = min(best, time.perf_counter() - t)
    return {"reports": len(rep), "best_s": best}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--copies", type=int, default=6)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    r = run(a.copies, a.repeat)
    print(f"{r['reports']:,} reports: load + clean {r['best_s'] * 1e3:.1f} ms "
          f"({r['reports'] / r['best_s']:,.0f} reports/s)")


if __name__ == "__main__":
    main()
