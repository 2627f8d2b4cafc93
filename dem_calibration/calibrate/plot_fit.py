#!/usr/bin/python3
"""Draws fit.png from curves.csv (written by suffusion-calibrate --report): the stress ratio q/p
and the volumetric strain against the axial strain, data (points) and fitted law (lines), one
colour per test.

Usage: plot_fit.py CURVES.csv OUT.png
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path, png_path):
    tests = {}
    with open(csv_path) as handle:
        for row in csv.DictReader(handle):
            tests.setdefault(int(row["test"]), []).append(row)
    if not tests:
        sys.exit(f"{csv_path}: no rows")
    figure, (top, bottom) = plt.subplots(1, 2, figsize=(11, 4.2))
    for index, rows in sorted(tests.items()):
        colour = f"C{index % 10}"
        # Every test starts isotropic and unstrained (η = 0, εv = 0), the point the fit leaves out.
        strain = [0.0] + [100 * float(r["eps_axial"]) for r in rows]

        def column(name, scale=1.0):
            return [0.0] + [scale * float(r[name]) for r in rows]

        label = f"{float(rows[0]['confining']) / 1e3:.0f} kPa ({os.path.basename(rows[0]['file'])})"
        top.plot(strain, column("eta_data"), "o", color=colour, markersize=3, label=label)
        top.plot(strain, column("eta_fit"), "-", color=colour)
        bottom.plot(strain, column("eps_vol_data", 100), "o", color=colour, markersize=3)
        bottom.plot(strain, column("eps_vol_fit", 100), "-", color=colour)
    top.set_xlabel("axial strain ε1 [%]")
    top.set_ylabel("stress ratio η = q/p")
    top.legend(fontsize=7)
    bottom.set_xlabel("axial strain ε1 [%]")
    bottom.set_ylabel("volumetric strain εv [%] (compression positive)")
    for axes in (top, bottom):
        axes.grid(alpha=0.3)
    figure.suptitle("suffusion-calibrate: data (points) and fitted Chang–Hicher law (lines)", fontsize=10)
    figure.tight_layout()
    # Written under a temporary name and renamed, so that no partial PNG is left.
    temporary = png_path + ".partial.png"
    figure.savefig(temporary, dpi=150, bbox_inches="tight")
    os.replace(temporary, png_path)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
