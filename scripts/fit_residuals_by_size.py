#!/usr/bin/python3
"""Where the shipped learned fits miss: their log residuals split by the size of the printed value.

The CIE tables print r x 10^4 with a fixed resolution (data/rtables/README.md): whole units, and for the small
values of R1-R4 one decimal. A value printed as 3 stands for anything in [2.5, 3.5): its rounding alone is a
relative error of up to 17 %. This script reads each shipped fit (tables/<T>-learned-fit.h5, /fit/measured and
/fit/fitted at 1 deg) and the table's CSV (for the printed digits), and prints a markdown table: the rms log error
over every fitted cell, over the cells printed >= 10 and < 10, the share of the squared error that the small cells
carry, and the rounding floor (the rms log error a perfect model would still show from the printed resolution
alone, rounding taken as uniform).

Usage: scripts/fit_residuals_by_size.py [SOURCE_DIR]   (docs/fit-data/residuals-by-size.md is its output)
"""
import csv
import math
import os
import sys

import numpy as np

from fit_summary import table_at

TABLES = ["R1", "R2", "R3", "R4", "C1", "C2"]


def printed_resolution(path):
    """Per cell of the CSV (29 x 20), the resolution of the printed r x 10^4 (NaN where blank)."""
    rows = list(csv.reader(open(path)))[1:]
    res = np.full((len(rows), len(rows[0]) - 1), np.nan)
    for i, row in enumerate(rows):
        for j, cell in enumerate(row[1:]):
            cell = cell.strip()
            if cell:
                decimals = len(cell.split(".")[1]) if "." in cell else 0
                res[i, j] = 10.0 ** -decimals
    return res


def main():
    source = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    print("| table | rms log, all cells | cells printed >= 10 | cells printed < 10 | share of the squared error "
          "in the small cells | rounding floor |")
    print("|---|---|---|---|---|---|")
    for t in TABLES:
        table = table_at(os.path.join(source, "tables", "%s-learned-fit.h5" % t))
        measured, fitted = table["measured"], table["fitted"]
        resolution = printed_resolution(os.path.join(source, "data", "rtables", "%s.csv" % t))
        cells = table["used"] & np.isfinite(measured) & (measured > 0)
        e = np.log(fitted[cells] / measured[cells])
        printed = measured[cells] * 1e4
        small = printed < 10
        floor = np.sqrt(np.mean((resolution[cells] / (math.sqrt(12) * printed)) ** 2))
        rms = lambda x: 100 * math.sqrt(np.mean(x ** 2)) if x.size else float("nan")  # noqa: E731
        print("| %s | %.1f %% | %.1f %% (%d) | %.1f %% (%d) | %.0f %% | %.1f %% |"
              % (t, rms(e), rms(e[~small]), (~small).sum(), rms(e[small]), small.sum(),
                 100 * np.sum(e[small] ** 2) / np.sum(e ** 2), 100 * floor))


if __name__ == "__main__":
    main()
